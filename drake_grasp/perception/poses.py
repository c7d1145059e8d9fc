"""Random object poses seen whole by both cameras, and pose perturbations: the
test and benchmark sets of the estimator (seeded, so runs repeat)."""

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from .rig import StereoRigParams
from .silhouette import SilhouetteModel


def random_pose_in_view(rng: np.random.Generator, model: SilhouetteModel, rig: StereoRigParams,
                        distance: tuple[float, float] = (0.4, 0.8), margin_px: float = 10,
                        attempts: int = 1000) -> np.ndarray:
    """A random T_WO (4x4) with the object whole in both images.

    Parameters
    ----------
    rng : numpy.random.Generator
    model : SilhouetteModel
        The object's model (its mesh decides what is in view).
    rig : StereoRigParams
    distance : (float, float)
        Range (m) of the distance from the left camera to the object's centre.
    margin_px : float
        Every mesh vertex lands at least this far inside both images.

    Raises
    ------
    RuntimeError
        If no pose in ``attempts`` fits (a distance range too close for the object).
    """
    low, high = distance
    if not 0 < low <= high:
        raise ValueError(f"distance must be (low, high) with 0 < low <= high; got {distance}")
    for _ in range(attempts):
        R = Rotation.random(random_state=rng).as_matrix()
        ray = np.array([rng.uniform(-0.6, 0.6) * rig.width, rng.uniform(-0.6, 0.6) * rig.height,
                        2 * rig.focal])
        T_RO = np.eye(4)
        T_RO[:3, :3] = R
        T_RO[:3, 3] = rng.uniform(low, high) * ray / np.linalg.norm(ray) - R @ model.center
        T_WO = rig.T_WR @ T_RO
        pixels, depths = rig.project(model.vertices @ T_WO[:3, :3].T + T_WO[:3, 3])
        inside = ((pixels[..., 0] >= margin_px) & (pixels[..., 0] <= rig.width - 1 - margin_px)
                  & (pixels[..., 1] >= margin_px)
                  & (pixels[..., 1] <= rig.height - 1 - margin_px) & (depths > 0))
        if inside.all():
            return T_WO
    raise RuntimeError(f"no pose {distance} m from the rig keeps the object in both views")


def perturb(rng: np.random.Generator, T: ArrayLike, translation: float = 0.01,
            angle: float = np.radians(5.0)) -> np.ndarray:
    """T (4x4) moved by exactly ``translation`` (m) in a random direction and turned by
    exactly ``angle`` (rad) about a random axis through its origin."""
    direction = rng.normal(size=3)
    axis = rng.normal(size=3)
    out = np.array(T, dtype=float)
    out[:3, :3] = Rotation.from_rotvec(angle * axis / np.linalg.norm(axis)).as_matrix() @ out[:3, :3]
    out[:3, 3] += translation * direction / np.linalg.norm(direction)
    return out
