"""The calibrated stereo pair (sec. 6): its parameters and the pinhole model the
estimator uses, matched to what Drake renders (docs/conventions.md; drake-notes.md's
half-pixel offset). No pydrake here.

The rig's frame R: the left camera sits at R, the right one ``baseline`` along R's +x;
both look along R's +z with Drake's camera axes (x right, y down, z forward).
"""

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation
from numpy.typing import ArrayLike

from ..fields import ConfigError, number, numbers

#: Where Drake's renderers put a point, against the documented cx = w/2 - 0.5: the
#: images come out shifted by -0.5 px in u and v (measured; pinned by a test).
RENDER_OFFSET = -0.5


def look_at(eye: ArrayLike, target: ArrayLike) -> np.ndarray:
    """T_WR (4x4) of a rig at ``eye`` looking at ``target``, the image's x horizontal."""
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


def _default_pose() -> np.ndarray:
    """T_WR looking down at a table point 0.6 m ahead, from 0.45 m up (4x4): the default
    scenario's (:class:`RigConfig`)."""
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
    T_WR : (4, 4) array
        The rig's pose in the world (or in its parent frame).
    """

    width: int = 640
    height: int = 480
    fov_y: float = float(np.radians(45.0))
    baseline: float = 0.10
    depth_range: tuple[float, float] = (0.1, 2.0)
    T_WR: np.ndarray = field(default_factory=_default_pose)

    def __post_init__(self) -> None:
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
        T = np.asarray(self.T_WR, dtype=float)
        if T.shape != (4, 4) or not np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3),
                                                atol=1e-9):
            raise ValueError("T_WR must be a 4x4 rigid transform")
        object.__setattr__(self, "T_WR", T)

    @property
    def focal(self) -> float:
        """Focal length in pixels (square pixels)."""
        return 0.5 * self.height / np.tan(0.5 * self.fov_y)

    @property
    def principal_point(self) -> tuple[float, float]:
        """(cx, cy) of the model that matches Drake's images: w/2 - 0.5 + RENDER_OFFSET."""
        return (0.5 * self.width - 0.5 + RENDER_OFFSET, 0.5 * self.height - 0.5 + RENDER_OFFSET)

    def camera_poses(self, T_WR: ArrayLike | None = None) -> np.ndarray:
        """T_WC of the left and right cameras (2, 4, 4) for the rig at T_WR."""
        T = self.T_WR if T_WR is None else np.asarray(T_WR, dtype=float)
        right = np.eye(4)
        right[0, 3] = self.baseline
        return np.stack([T, T @ right])

    def camera(self, side: str = "left", T_WR: ArrayLike | None = None) -> "PinholeCamera":
        """The :class:`PinholeCamera` ``side`` ("left" or "right") of the rig at T_WR."""
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right'; got {side!r}")
        cx, cy = self.principal_point
        T_WC = self.camera_poses(T_WR)[0 if side == "left" else 1]
        return PinholeCamera(self.width, self.height, self.focal, cx, cy, T_WC)

    def project(self, points_W: ArrayLike,
                T_WR: ArrayLike | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (2, ..., 2) (u, v) of world points (..., 3) in both cameras,
        and their depths (2, ...) along each camera's z."""
        points = np.asarray(points_W, dtype=float)
        cx, cy = self.principal_point
        pixels, depths = [], []
        for T_WC in self.camera_poses(T_WR):
            local = (points - T_WC[:3, 3]) @ T_WC[:3, :3]
            depth = local[..., 2]
            pixels.append(np.stack([self.focal * local[..., 0] / depth + cx,
                                    self.focal * local[..., 1] / depth + cy], axis=-1))
            depths.append(depth)
        return np.stack(pixels), np.stack(depths)


@dataclass(frozen=True)
class PinholeCamera:
    """One camera: intrinsics (pixels) and its pose T_WC (4x4), Drake's camera axes."""

    width: int
    height: int
    focal: float
    cx: float
    cy: float
    T_WC: np.ndarray

    def project(self, points_W: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (..., 2) and depths (...) of world points (..., 3)."""
        local = (np.asarray(points_W, dtype=float) - self.T_WC[:3, 3]) @ self.T_WC[:3, :3]
        depth = local[..., 2]
        return np.stack([self.focal * local[..., 0] / depth + self.cx,
                         self.focal * local[..., 1] / depth + self.cy], axis=-1), depth


@dataclass
class RigError:
    """A calibration error: the rig's pose the estimator uses is its true pose moved by
    ``translation`` (m) and turned by ``rpy`` (roll, pitch, yaw in rad), both in the
    rig's own frame."""

    translation: list[float] = numbers([0.0, 0.0, 0.0], size=3, low=-0.5, high=0.5,
                                       unit="m")
    rpy: list[float] = numbers([0.0, 0.0, 0.0], size=3, low=-0.5, high=0.5, unit="rad")

    def transform(self) -> np.ndarray:
        """T_RR' (4x4): the believed rig frame R' in the true one R."""
        T = np.eye(4)
        T[:3, :3] = Rotation.from_euler("xyz", self.rpy).as_matrix()
        T[:3, 3] = self.translation
        return T


@dataclass
class RigConfig:
    """The stereo rig of a scenario: where it stands and looks, its images and its rate."""

    #: The left camera's position (m, world frame) ...
    eye: list[float] = numbers([0.0, -0.45, 0.45], size=3, low=-5.0, high=5.0, unit="m")
    #: ... and the point it looks at; the image's x stays horizontal.
    target: list[float] = numbers([0.0, 0.15, 0.05], size=3, low=-5.0, high=5.0, unit="m")
    #: Width and height (px) of every image.
    image_size: list[int] = numbers([640, 480], size=2, low=16, high=4096, integer=True,
                                    unit="px")
    #: Vertical field of view (rad).
    fov_y: float = number(float(np.radians(45.0)), low=float(np.radians(1.0)),
                          high=float(np.radians(150.0)), unit="rad")
    #: From the left camera to the right one (m), along the image's x.
    baseline: float = number(0.10, low=0.0, low_open=True, high=1.0, unit="m")
    #: Near and far limits (m) of the rendered depth.
    depth_range: list[float] = numbers([0.1, 2.0], size=2, low=0.0, low_open=True, high=100.0,
                                       unit="m")
    #: The cameras' frame rate (Hz); the estimator fits every frame.
    rate: float = number(15.0, low=0.0, low_open=True, high=240.0, unit="Hz")
    #: Standard deviation (grey levels of 255) of Gaussian noise added to each channel
    #: of each pixel of the colour images, drawn afresh every frame; 0 for none.
    noise: float = number(0.0, low=0.0, high=64.0)
    #: How far the rig's pose the estimator uses is off its true pose (a calibration
    #: error); the images are rendered from the true pose.
    calibration_error: RigError = field(default_factory=RigError)

    def check_more(self, path: str) -> None:
        if not self.depth_range[0] < self.depth_range[1]:
            raise ConfigError(f"{path}.depth_range must be (near, far) with near < far; got "
                              f"{self.depth_range!r}")
        if self.eye[2] <= 0.0:
            raise ConfigError(f"{path}.eye must be above the table's top (z > 0 m); got "
                              f"z = {self.eye[2]:g} m")
        view = np.subtract(self.target, self.eye)
        if np.linalg.norm(view) < 1e-3:
            raise ConfigError(f"{path}.eye and {path}.target must differ")
        if np.linalg.norm(np.cross(view, [0.0, 0.0, 1.0])) < 1e-6 * np.linalg.norm(view):
            raise ConfigError(f"{path}: the rig must not look straight up or down (from "
                              f"{path}.eye to {path}.target)")

    def params(self, calibrated: bool = False) -> StereoRigParams:
        """The rig's StereoRigParams: its true pose, or with ``calibrated`` the pose the
        estimator believes (moved by ``calibration_error``)."""
        width, height = self.image_size
        near, far = self.depth_range
        T_WR = look_at(self.eye, self.target)
        if calibrated:
            T_WR = T_WR @ self.calibration_error.transform()
        return StereoRigParams(width=int(width), height=int(height), fov_y=float(self.fov_y),
                               baseline=float(self.baseline),
                               depth_range=(float(near), float(far)), T_WR=T_WR)

