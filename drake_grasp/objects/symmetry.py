"""An object's symmetry group and the operations that planning, estimation and the target
lookup take from it: pose differences up to the group, equal contact sets, the copies of
a grasp, the turns the cameras cannot see and the turn-over a view cannot tell apart.

Every branch on the kind of symmetry lives here; the rest of the package asks a
:class:`Symmetry` and never tests its ``kind``.
"""

from dataclasses import dataclass, field
from itertools import combinations

import numpy as np

from ..cga import rotation_matrix

#: The kinds of symmetry, from none to every rotation about a point.
KINDS = ("none", "discrete", "axial", "spherical")


@dataclass(frozen=True)
class Symmetry:
    """The rotations that leave an object unchanged, about its symmetry centre.

    Attributes
    ----------
    kind : str
        "none", "discrete" (the finite group ``rotations``), "axial" (every rotation
        about ``axis`` through ``center``, plus ``rotations``, e.g. a flip), or
        "spherical" (every rotation about ``center``).
    axis : (3,) array or None
        The axis of an axial symmetry (a unit vector in O).
    rotations : (k, 3, 3) array
        The discrete rotations (the identity included), about ``center``.
    center : (3,) array
        The point of O that every symmetry fixes (the origin by default).

    Examples
    --------
    >>> import numpy as np
    >>> can = Symmetry("axial", axis=[0, 0, 1])
    >>> can.difference(np.eye(4), np.diag([-1.0, -1.0, 1.0, 1.0]))   # a half turn about z
    (0.0, 0.0)
    """

    kind: str = "none"
    axis: np.ndarray | None = None
    rotations: np.ndarray = field(default_factory=lambda: np.eye(3)[None])
    center: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"unknown symmetry kind {self.kind!r}; known: {', '.join(KINDS)}")
        if self.kind == "axial" and self.axis is None:
            raise ValueError("an axial symmetry needs its axis")
        if self.axis is not None:
            axis = np.asarray(self.axis, dtype=float)
            if axis.shape != (3,) or not np.all(np.isfinite(axis)) or not np.linalg.norm(axis):
                raise ValueError(f"a symmetry's axis must be a finite non-zero 3-vector; got "
                                 f"{self.axis!r}")
            object.__setattr__(self, "axis", axis / np.linalg.norm(axis))
        center = np.asarray(self.center, dtype=float)
        if center.shape != (3,) or not np.all(np.isfinite(center)):
            raise ValueError(f"a symmetry's center must be a finite 3-vector; got "
                             f"{self.center!r}")
        object.__setattr__(self, "center", center)
        rotations = np.asarray(self.rotations, dtype=float)
        if rotations.ndim != 3 or rotations.shape[1:] != (3, 3):
            raise ValueError(f"a symmetry's rotations must be a (k, 3, 3) array; got shape "
                             f"{rotations.shape}")
        object.__setattr__(self, "rotations", rotations)

    # ---- poses --------------------------------------------------------------------------
    def difference(self, T_a: np.ndarray, T_b: np.ndarray) -> tuple[float, float]:
        """How far apart two poses (4x4) of the object are, up to its symmetry.

        Returns
        -------
        (float, float)
            The smallest rotation angle (rad) between them over the symmetry group, and
            the distance (m) between the positions of the symmetry centre, which every
            symmetry leaves in place. Rotations about an axial symmetry's axis, and all
            rotations of a spherical one, count as no difference.
        """
        T_a, T_b = np.asarray(T_a, dtype=float), np.asarray(T_b, dtype=float)
        distance = float(np.linalg.norm(T_a[:3, :3] @ self.center + T_a[:3, 3]
                                        - T_b[:3, :3] @ self.center - T_b[:3, 3]))
        if self.kind == "spherical":
            return 0.0, distance
        R_a, R_b = T_a[:3, :3], T_b[:3, :3]
        if self.kind == "axial":       # the angle between the axes, over the extras
            a, b = R_a @ self._axis, R_b @ self.rotations @ self._axis
            angles = np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), b @ a)
        else:                          # the angle of the relative rotation (atan2: exact
            relative = R_a.T @ R_b @ self.rotations          # near zero as well)
            skew = relative - np.swapaxes(relative, -1, -2)
            sine = 0.5 * np.linalg.norm(skew[..., [2, 0, 1], [1, 2, 0]], axis=-1)
            cosine = 0.5 * (np.trace(relative, axis1=-2, axis2=-1) - 1.0)
            angles = np.arctan2(sine, cosine)
        return float(np.min(angles)), distance

    @property
    def _axis(self) -> np.ndarray:
        """The axis of an axial symmetry (the constructor requires one)."""
        assert self.axis is not None
        return self.axis

    @property
    def of_revolution(self) -> bool:
        """Whether every turn about one axis is in the group (a solid of revolution)."""
        return self.kind == "axial"

    @property
    def continuous(self) -> bool:
        """Whether the group holds every turn about an axis (axial) or a point (spherical)."""
        return self.kind in ("axial", "spherical")

    def unseen_axes(self, R: np.ndarray) -> np.ndarray:
        """Unit axes (k, 3), through ``center``, of the turns that leave the object as it
        was, in the frame that R (3x3) turns O into: none, its axis (axial) or any three
        (spherical). A view cannot pin a pose along them."""
        if self.kind == "spherical":
            return np.eye(3)
        if self.kind == "axial":
            return (R @ self._axis)[None]
        return np.zeros((0, 3))

    def turns_over(self, axis: np.ndarray, tolerance: float = 1e-6) -> bool:
        """Whether a rotation of the group turns the unit ``axis`` (in O) exactly end over
        end (onto -axis, within ``tolerance`` of the cosine)."""
        if self.kind == "spherical":
            return True
        return bool(np.any(self.rotations @ axis @ axis < -1.0 + tolerance))

    def order_about(self, axis: np.ndarray) -> int:
        """How many rotations of the discrete group keep the unit ``axis`` (in O) in place
        (1 for the identity alone); an axial symmetry's own axis or a sphere's any axis
        has every turn, reported as 0."""
        if self.kind == "spherical" or (self.kind == "axial" and abs(axis @ self._axis) > 1 - 1e-9):
            return 0
        return int(np.count_nonzero(self.rotations @ axis @ axis > 1 - 1e-9))

    def turn_over(self, about: np.ndarray) -> np.ndarray | None:
        """The half turn (4x4, in O) across an axial symmetry's axis through ``about``,
        when the group does not already hold it; None otherwise. Seen along its axis, a
        bottle's outline is the same either way round: this is the pose to compare."""
        if self.kind != "axial" or self.turns_over(self._axis):
            return None
        across = np.cross(self._axis, [1.0, 0.0, 0.0])
        if np.linalg.norm(across) < 0.1:
            across = np.cross(self._axis, [0.0, 1.0, 0.0])
        T = np.eye(4)
        T[:3, :3] = rotation_matrix(across, np.pi)
        T[:3, 3] = about - T[:3, :3] @ about
        return T

    # ---- copies of a grasp --------------------------------------------------------------
    def spin_rotations(self, count: int, up: np.ndarray) -> np.ndarray:
        """``count`` rotations (count, 3, 3) evenly spaced about the axis (axial) or
        about ``up`` (spherical; any other kind, the identity alone): the continuous
        part of the group, sampled for :meth:`copies`."""
        if not self.continuous:
            return np.eye(3)[None]
        axis = self._axis if self.kind == "axial" else np.asarray(up, dtype=float)
        angles = 2 * np.pi * np.arange(int(count)) / int(count)
        return rotation_matrix(np.broadcast_to(axis, (len(angles), 3)), angles)

    def copies(self, R_WO: np.ndarray, up: np.ndarray, spins: np.ndarray) -> np.ndarray:
        """The symmetry transforms S (k, 4, 4) of O that keep the object standing as its
        grasps were planned (O's z as near ``up``, in W, as the group allows), for the
        object at orientation R_WO: a target T_OH is also the target T_OH' = S T_OH.

        ``spins`` (:meth:`spin_rotations`) sample the continuous turns; the identity
        alone without a symmetry."""
        if self.kind == "none":
            return np.eye(4)[None]
        if self.kind == "spherical":        # upright in the world, at every yaw
            rotations = R_WO.T @ spins
        else:
            standing = (self.rotations[:, :, 2] @ R_WO.T) @ np.asarray(up, dtype=float)
            extras = self.rotations[standing >= standing.max() - 1e-6]
            if self.kind == "axial":
                rotations = (extras[:, None] @ spins[None]).reshape(-1, 3, 3)
            else:
                rotations = extras
        S = np.tile(np.eye(4), (len(rotations), 1, 1))
        S[:, :3, :3] = rotations
        S[:, :3, 3] = self.center - rotations @ self.center
        return S

    # ---- contact sets -------------------------------------------------------------------
    def same_contacts(self, a: np.ndarray, b: np.ndarray, tolerance: float) -> bool:
        """Whether two contact sets (3, 3) in O are one grasp up to the symmetry, within
        ``tolerance`` (m): equal invariants (the gaps, and the heights and radii about
        the axis, or the distances to the centre) for a continuous group, a rotation of
        the group mapping one onto the other for a discrete one."""
        if self.continuous:
            return bool(np.abs(self._invariants(a) - self._invariants(b)).max() <= tolerance)
        return any(np.abs((a - self.center) @ R.T - (b - self.center)).max() <= tolerance
                   for R in self.rotations)

    def _invariants(self, contacts: np.ndarray) -> np.ndarray:
        """What every rotation of a continuous group leaves unchanged of contacts (3, 3)."""
        gaps = [np.linalg.norm(contacts[i] - contacts[j]) for i, j in combinations(range(3), 2)]
        relative = contacts - self.center
        if self.kind == "spherical":
            return np.concatenate([gaps, np.linalg.norm(relative, axis=-1)])
        height = relative @ self._axis
        radius = np.linalg.norm(relative - height[:, None] * self._axis, axis=-1)
        return np.concatenate([gaps, height, radius])


__all__ = ["Symmetry", "KINDS"]
