"""Grasp candidates and the plan that lists them (best first, with reasons for the
styles that found none)."""

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from ..objects.surface import ParametricSurface
from .quality import GraspQuality


@dataclass(frozen=True)
class PalmContact:
    """The palm's contact in a style-2 grasp (sec. 7.2).

    Attributes
    ----------
    center : (3,) array
        Centre of the three support points x1, x2, x3 (the hand base's centre).
    normal : (3,) array
        Outward normal of the plane π1 = x1 ∧ x2 ∧ x3 ∧ e∞ (the palm pushes along -normal).
    points : (3, 3) array
        The support points, 25 mm apart, on the surface.
    params : (3, 2) array
        Their (s, t).
    normals : (3, 3) array
        The surface's outward normals there.
    bulge : float
        How far (m) the surface between the points stands out past π1 towards the palm
        (the sagitta of a curved surface; 0 on a flat face). A flat palm resting on the
        object touches the bulge, this far from the three points' plane.
    touch : (3,) array
        Where it touches: the surface point that stands out most (the centre if flat).
    """

    center: np.ndarray
    normal: np.ndarray
    points: np.ndarray
    params: np.ndarray
    normals: np.ndarray
    bulge: float
    touch: np.ndarray


@dataclass(frozen=True)
class GraspCandidate:
    """A grasp of an object: one contact per finger, in the object frame O.

    Attributes
    ----------
    style : int
        1, 2 or 3 (sec. 7.1-7.3).
    params : (3, 2) array
        (s, t) of each contact, rows ordered by finger (F1, F2, F3).
    contacts, normals : (3, 3) arrays
        Contact points and outward surface normals, rows F1, F2, F3.
    forces : (3,) array
        The normal-force magnitudes of the equilibrium (F1, F2, F3), summing to 1 with
        the palm's share in style 2.
    net_force : float
        |Σ f_i N_i| of the forces above (palm included), in units of the total force.
    net_moment : float
        |Σ f_i (p_i - c) × N_i| / λ, with c the centre of mass and λ the torque scale.
    quality : GraspQuality
    palm : PalmContact or None
        The palm contact of a style-2 grasp.
    """

    style: int
    params: np.ndarray
    contacts: np.ndarray
    normals: np.ndarray
    forces: np.ndarray
    net_force: float
    net_moment: float
    quality: GraspQuality
    palm: PalmContact | None = None

    @property
    def residuals(self) -> tuple[float, float]:
        """(net force, net moment) of the equilibrium."""
        return self.net_force, self.net_moment


class GraspPlan(list[GraspCandidate]):
    """The candidates of :func:`plan_grasps`, best first (a list), with ``reasons``:
    for every requested style that found no grasp, why not."""

    def __init__(self, candidates: Iterable[GraspCandidate], reasons: Mapping[int, str],
                 object_name: str) -> None:
        super().__init__(candidates)
        self.reasons = dict(reasons)
        self.object_name = object_name

    def best(self, style: int) -> GraspCandidate | None:
        """The best candidate of ``style``, or None (see ``reasons[style]``)."""
        return next((c for c in self if c.style == style), None)

    def __repr__(self) -> str:
        return (f"GraspPlan({self.object_name}: {len(self)} candidates, styles "
                f"{sorted({c.style for c in self})}, reasons {self.reasons})")


@dataclass(frozen=True)
class ObjectModel:
    """What the planners need of an object, computed once: surface samples, the solid's
    centre of mass, its torque scale and principal axis."""

    surface: ParametricSurface
    params: np.ndarray          # (M, 2)
    points: np.ndarray          # (M, 3)
    normals: np.ndarray         # (M, 3)
    center: np.ndarray          # (3,) the solid's centre of mass
    torque_scale: float         # λ: largest distance from the centre to the surface
    principal_axis: np.ndarray  # (3,) L_p's direction (unit)
    extent: np.ndarray | None = field(default=None)   # (3,) full widths along its principal axes
