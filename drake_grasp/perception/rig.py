"""The calibrated stereo pair (sec. 6): its parameters and the pinhole model the
estimator uses, matched to what Drake renders (docs/conventions.md; drake-notes.md's
half-pixel offset). No pydrake here.

The rig's frame R: the left camera sits at R, the right one ``baseline`` along R's +x;
both look along R's +z with Drake's camera axes (x right, y down, z forward).
"""

from dataclasses import dataclass, field

import numpy as np

#: Where Drake's renderers put a point, against the documented cx = w/2 - 0.5: the
#: images come out shifted by -0.5 px in u and v (measured; pinned by a test).
RENDER_OFFSET = -0.5


def look_at(eye, target):
    """X_WR (4x4) of a rig at ``eye`` looking at ``target``, the image's x horizontal."""
    eye, target = np.asarray(eye, dtype=float), np.asarray(target, dtype=float)
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, [0.0, 0.0, 1.0])
    if np.linalg.norm(x) < 1e-6:
        raise ValueError("the rig must not look straight up or down")
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    T[:3, 3] = eye
    return T


def _default_pose():
    """X_WR looking down at a table point 0.6 m ahead, from 0.45 m up (4x4)."""
    return look_at([0.0, -0.45, 0.45], [0.0, 0.15, 0.05])


@dataclass(frozen=True)
class StereoRigParams:
    """A rectified stereo pair.

    Attributes
    ----------
    width, height : int
        Image size in pixels.
    fov_y : float
        Vertical field of view (rad).
    baseline : float
        Distance (m) from the left camera to the right one, along R's +x.
    depth_range : (float, float)
        Near and far limits (m) of the rendered depth.
    X_WR : (4, 4) array
        The rig's pose in the world (or in its parent frame).
    """

    width: int = 640
    height: int = 480
    fov_y: float = float(np.radians(45.0))
    baseline: float = 0.10
    depth_range: tuple = (0.1, 2.0)
    X_WR: np.ndarray = field(default_factory=_default_pose)

    def __post_init__(self):
        if not (isinstance(self.width, int) and isinstance(self.height, int)
                and self.width > 0 and self.height > 0):
            raise ValueError(f"width and height must be positive integers; got "
                             f"{self.width} x {self.height}")
        if not 0 < self.fov_y < np.pi:
            raise ValueError(f"fov_y must lie in (0, π) rad; got {self.fov_y}")
        if not self.baseline > 0:
            raise ValueError(f"baseline must be > 0 m; got {self.baseline}")
        near, far = self.depth_range
        if not 0 < near < far:
            raise ValueError(f"depth_range must be (near, far) with 0 < near < far; got "
                             f"{self.depth_range}")
        T = np.asarray(self.X_WR, dtype=float)
        if T.shape != (4, 4) or not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3),
                                                atol=1e-9):
            raise ValueError("X_WR must be a 4x4 rigid transform")
        object.__setattr__(self, "X_WR", T)

    @property
    def focal(self):
        """Focal length in pixels (square pixels)."""
        return 0.5 * self.height / np.tan(0.5 * self.fov_y)

    @property
    def principal_point(self):
        """(cx, cy) of the model that matches Drake's images: w/2 - 0.5 + RENDER_OFFSET."""
        return (0.5 * self.width - 0.5 + RENDER_OFFSET, 0.5 * self.height - 0.5 + RENDER_OFFSET)

    def camera_poses(self, X_WR=None):
        """X_WC of the left and right cameras (2, 4, 4) for the rig at X_WR."""
        T = self.X_WR if X_WR is None else np.asarray(X_WR, dtype=float)
        right = np.eye(4)
        right[0, 3] = self.baseline
        return np.stack([T, T @ right])

    def camera(self, side="left", X_WR=None):
        """The :class:`PinholeCamera` ``side`` ("left" or "right") of the rig at X_WR."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right'; got {side!r}")
        cx, cy = self.principal_point
        X_WC = self.camera_poses(X_WR)[0 if side == "left" else 1]
        return PinholeCamera(self.width, self.height, self.focal, cx, cy, X_WC)

    def project(self, points_W, X_WR=None):
        """Pixel coordinates (2, ..., 2) (u, v) of world points (..., 3) in both cameras,
        and their depths (2, ...) along each camera's z."""
        points = np.asarray(points_W, dtype=float)
        cx, cy = self.principal_point
        pixels, depths = [], []
        for X_WC in self.camera_poses(X_WR):
            local = (points - X_WC[:3, 3]) @ X_WC[:3, :3]
            depth = local[..., 2]
            pixels.append(np.stack([self.focal * local[..., 0] / depth + cx,
                                    self.focal * local[..., 1] / depth + cy], axis=-1))
            depths.append(depth)
        return np.stack(pixels), np.stack(depths)


@dataclass(frozen=True)
class PinholeCamera:
    """One camera: intrinsics (pixels) and its pose X_WC (4x4), Drake's camera axes."""

    width: int
    height: int
    focal: float
    cx: float
    cy: float
    X_WC: np.ndarray

    def project(self, points_W):
        """Pixel coordinates (..., 2) and depths (...) of world points (..., 3)."""
        local = (np.asarray(points_W, dtype=float) - self.X_WC[:3, 3]) @ self.X_WC[:3, :3]
        depth = local[..., 2]
        return np.stack([self.focal * local[..., 0] / depth + self.cx,
                         self.focal * local[..., 1] / depth + self.cy], axis=-1), depth
