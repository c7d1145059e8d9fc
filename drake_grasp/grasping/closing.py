"""Targets found hand first, for the shapes on which the paper's styles give no feasible
target: the open hand is set facing the object with its palm a little off it, and each
finger is closed until its rounded tip touches (the approach-and-close of GraspIt!). The
tips' contacts, where friction closes the grasp, are then solved like any other target's
(``refine_with_clearance`` and the checks of ``solve_target``).

The hand shapes are the paper's: the fingers 120° apart (spread 60°) for style 1, F1 and
F2 side by side facing F3 (spread 0) for style 3. The poses are tried in a fixed order,
from above first and then from the sides, and the search stops at the first ``keep``
feasible targets.
"""

from collections import Counter
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from ..cga import Motor, from_matrix
from ..hand import BarrettKinematics
from ..objects.distance import SurfaceDistance
from ..objects.surface import ParametricSurface
from .candidates import ObjectModel
from .target import (GraspTarget, _assembled, _fingertips_in_object, _hand_frames,
                     _hand_surface_table, _margins, _measure, _named, _object_gap,
                     _perpendicular, _placed, _support_gap, refine_with_clearance,
                     _surface_params_near)

#: The spread of each style's hand shape (rad).
SPREADS = {1: float(np.radians(60.0)), 3: 0.0}
#: How far (m) the open hand's palm and knuckles stand off the object as the fingers close.
STANDOFFS = (0.005, 0.02, 0.04, 0.06)
#: The hand's turns (rad) about a vertical approach (from above) and a horizontal one.
TOP_ROLLS = tuple(np.radians(np.arange(0.0, 180.0, 30.0)))
SIDE_ROLLS = (0.0, float(np.pi / 2))
#: Side approaches: this many directions about the vertical, aimed at these fractions of
#: the object's height.
SIDE_DIRECTIONS = 8
SIDE_HEIGHTS = (0.5, 0.75)
#: Every how many of the palm's surface points place it (2.5-3 mm apart: 8-9 mm then);
#: a target found is checked on all of the hand's.
STRIDE = 3
#: Inner-joint angles scanned while a finger closes (then FINGER_BISECTIONS onto its
#: first touch).
CLOSING_STEPS = 24
FINGER_BISECTIONS = 8
#: Bisections of the palm's standoff (over 0.3 m: 0.3 mm).
BISECTIONS = 10
#: Most landings solved (each by refine_with_clearance, 0.2-1.5 s) per style.
LANDINGS = 4


def _approaches(model: ObjectModel, up: np.ndarray) -> Iterator[tuple[np.ndarray, np.ndarray,
                                                                        np.ndarray]]:
    """(aim point, approach direction z_H, x_H) in O, from above first, then the sides."""
    heights = model.points @ up
    low, high = heights.min(), heights.max()
    centre = model.center - (model.center @ up) * up
    e1 = _perpendicular(up)
    e2 = np.cross(up, e1)
    for roll in TOP_ROLLS:
        yield centre + high * up, -up, np.cos(roll) * e1 + np.sin(roll) * e2
    for fraction in SIDE_HEIGHTS:
        for k in range(SIDE_DIRECTIONS):
            angle = 2 * np.pi * k / SIDE_DIRECTIONS
            d = -(np.cos(angle) * e1 + np.sin(angle) * e2)
            for roll in SIDE_ROLLS:
                x = np.cos(roll) * up + np.sin(roll) * np.cross(d, up)
                yield centre + (low + fraction * (high - low)) * up, d, x


class _Closing:
    """The open hand placed about an object and its fingers closed (see the module)."""

    def __init__(self, kinematics: BarrettKinematics, distance: SurfaceDistance,
                 support: tuple[np.ndarray, float] | None) -> None:
        self.kinematics, self.distance, self.support = kinematics, distance, support
        local, frame, parts = _hand_surface_table(kinematics.params)
        self.local, self.frame, self.parts = local, frame, parts
        self.margins = _margins(parts)
        # The palm and the knuckles, every STRIDE-th point, for placing the palm.
        self.palm = np.flatnonzero(np.isin(parts, ("palm", "knuckle")))[::STRIDE]
        # Each finger's moving parts: its inner and outer link and its tip, in order.
        moving = np.unique(frame[np.isin(parts, ("inner link", "outer link", "tip"))])
        # What meets the object first as a finger closes: its pads' faces (the links' +y
        # sides: along the middle and both edges) and its rounded tip.
        width = kinematics.params.finger_width
        pad = ((parts == "tip") | (np.isin(parts, ("inner link", "outer link"))
               & np.isclose(local[:, 1], kinematics.params.D3)
               & (np.isclose(local[:, 2], 0.0) | np.isclose(np.abs(local[:, 2]), width / 2))))
        self.fingers = [np.flatnonzero(np.isin(frame, moving[3 * k:3 * k + 3]) & pad)
                        for k in range(3)]

    def gaps(self, points: np.ndarray, chosen: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Clearance (…, m) beyond each point's margin from the object and from the table."""
        phi = _object_gap(self.distance, points, self.margins[chosen])[0]
        if self.support is None:
            return phi, np.full_like(phi, np.inf)
        return phi, _support_gap(self.support, points)[0]

    def placed(self, T: np.ndarray, q: np.ndarray, chosen: np.ndarray) -> np.ndarray:
        frames = T @ _hand_frames(self.kinematics, q)
        return _placed(frames, self.local[chosen], self.frame[chosen])

    def palm_pose(self, aim: np.ndarray, z: np.ndarray, x: np.ndarray, spread: float,
                  standoff: float) -> tuple[np.ndarray | None, str]:
        """The hand pose T_OH with its palm facing along z towards ``aim``, x_H along x,
        backed off until the open hand's palm and knuckles clear the object by
        ``standoff``, and raised where they would reach below the table; or None and why
        not."""
        R = np.stack([x, np.cross(z, x), z], axis=1)
        palm = self.placed(np.eye(4), np.array([spread, 0.0, 0.0, 0.0]), self.palm)
        top = self.kinematics.params.palm_top

        def pose(at: np.ndarray, back: float) -> np.ndarray:
            T = np.eye(4)
            T[:3, :3], T[:3, 3] = R, at - (back + top) * z
            return T

        def gaps(at: np.ndarray, back: float) -> tuple[float, float]:
            T = pose(at, back)
            gap, table = self.gaps(palm @ T[:3, :3].T + T[:3, 3], self.palm)
            return float(gap.min()), float(table.min())

        for _ in range(2):                  # raised at most once: the sides are level
            low, high = 0.0, 0.3
            if gaps(aim, high)[0] < standoff:
                return None, "the open hand's palm cannot clear the object"
            for _ in range(BISECTIONS):
                middle = 0.5 * (low + high)
                if gaps(aim, middle)[0] < standoff:
                    low = middle
                else:
                    high = middle
            below = gaps(aim, high)[1]
            if below >= 0 or self.support is None:
                return pose(aim, high), ""
            aim = aim - below * self.support[0]
        return None, "the open hand's palm would be below the table"

    def close(self, T: np.ndarray, spread: float) -> tuple[np.ndarray | None, str]:
        """The joint angles at which each finger's rounded tip first touches the object,
        closing from the first angle at which the finger is clear (its pre-shape), or
        None and what touched first."""
        p = self.kinematics.params
        angles = np.linspace(p.inner_range[0], p.inner_range[1], CLOSING_STEPS)
        q = np.array([spread, 0.0, 0.0, 0.0])
        for k, chosen in enumerate(self.fingers):
            def gaps(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
                Q = np.tile(q, (len(theta), 1))
                Q[:, 1 + k] = theta
                return self.gaps(self.placed(T, Q, chosen), chosen)     # (n, m) each

            gap, table = gaps(angles)
            touching = np.minimum(gap, table).min(axis=1) < 0
            clear = np.flatnonzero(~touching)
            if not clear.size:
                return None, "a finger is in the object or the table at every angle"
            first = clear[0] + np.flatnonzero(touching[clear[0]:])
            if not first.size:
                return None, "a finger closes on nothing"
            low, high = angles[first[0] - 1], angles[first[0]]
            for _ in range(FINGER_BISECTIONS):
                middle = 0.5 * (low + high)
                if np.minimum(*gaps(np.array([middle]))).min() < 0:
                    high = middle
                else:
                    low = middle
            gap, table = (values[0] for values in gaps(np.array([high])))
            nearest = int(np.argmin(np.minimum(gap, table)))
            part = self.parts[chosen][nearest]
            if part != "tip" or table[nearest] < gap[nearest]:
                where = "the table" if table[nearest] < gap[nearest] else "the object"
                return None, f"{_named(part)} meets {where} first"
            q[1 + k] = low
        return q, ""


def closing_targets(obj: ParametricSurface, style: int, kinematics: BarrettKinematics,
                    model: ObjectModel, distance: SurfaceDistance,
                    support: tuple[np.ndarray, float] | None,
                    friction: float, pregrasp_distance: float, up: np.ndarray,
                    keep: int) -> tuple[list[GraspTarget], str]:
    """Up to ``keep`` feasible targets of ``style`` (1 or 3) found hand first (at most
    LANDINGS hand poses whose fingers all land on their tips are solved), and, when fewer
    are found, the commonest reason the poses failed."""
    from .styles import _balance, _candidate

    closing = _Closing(kinematics, distance, support)
    spread = SPREADS[style]
    found: list[GraspTarget] = []
    causes: Counter[str] = Counter()
    landings = 0
    for aim, z, x in _approaches(model, up):
        for standoff in STANDOFFS:
            if landings == LANDINGS:
                return found, causes.most_common(1)[0][0] if causes else ""
            T, cause = closing.palm_pose(aim, z, x, spread, standoff)
            if T is None:
                causes[cause] += 1
                continue
            q, cause = closing.close(T, spread)
            if q is None:
                causes[cause] += 1
                continue
            landings += 1
            M: Motor = from_matrix(T)
            tips, _ = _fingertips_in_object(kinematics, M, q)
            phi, normal = distance(tips)
            params = _surface_params_near(model, tips - phi[:, None] * normal)   # the feet
            M, q, params = refine_with_clearance(kinematics, obj, distance, params, M, q,
                                                 support)
            contacts, normals = obj.points(*params.T), obj.normals(*params.T)
            grasp = _candidate(model, style, params, _balance(model, contacts, normals),
                               friction)
            if not grasp.quality.force_closure:
                causes["the contacts the closed fingers reach do not close by friction"] += 1
                continue
            fit = _measure(kinematics, M, q, contacts, normals, distance, support)
            target = _assembled(kinematics, grasp, fit, M, q, np.full(3, np.nan),
                                pregrasp_distance, up, [])
            if not target.feasible:
                causes[target.reason] += 1
                continue
            found.append(replace(target, hand_first=True))
            if len(found) == keep:
                return found, ""
            break                                  # the next approach, not a farther palm
    return found, causes.most_common(1)[0][0] if causes else ""


__all__ = ["closing_targets", "SPREADS", "STANDOFFS"]
