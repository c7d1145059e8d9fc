"""Style 2's fingers closed as the BH8's TorqueSwitch closes them (sec. 7.2).

The paper places the palm (the centre of three surface points 25 mm apart on the hand
base's centre, the base along the normal of their plane π1) and leaves the fingers to
close. Here the palm is placed so, then backed off along π1's normal until no part of
the open hand is inside the object (the F1 and F2 knuckles stand 12 mm proud of the palm
plate, so a flat face rests on them). Each finger (spread 0: F1 and F2 side by side
against F3) then closes as :mod:`drake_grasp.hand.torque_switch` drives it: its inner and
outer joints together, the outer at a third, until a part of the finger touches; where
that part is the inner link, the clutch breaks away there and the outer joint alone
closes until the outer link or the tip touches too. The target's joint angles are where
the fingers stop, and its configuration q the motor command that drives them there
(:func:`~drake_grasp.hand.torque_switch.command_for`). The grasp's quality counts every
contact: the palm's, the links' and the tips'.

The simulated clutch breaks away on the load the contacts put on the inner joint, from
any part of the finger, and about 0.025 rad past the touch (the breakaway torque over the
PD's 20 N m/rad): a finger that stops here with its outer link or tip on the object breaks
away there once squeezed, and its outer link presses on where it touches.
"""

from dataclasses import dataclass

import numpy as np

from ..cga import Motor, from_matrix
from ..hand import BarrettKinematics
from ..hand.torque_switch import command_for
from ..objects.distance import SurfaceDistance
from .candidates import GraspCandidate, ObjectModel, PalmContact
from .quality import grasp_quality

#: Angles scanned while a finger closes (each joint over its range: 4° steps, 8 mm at the
#: tip), then bisected onto the first touch; angles scanned for its pre-shape.
STEPS, BISECTIONS, OPENING_STEPS = 36, 18, 24
#: Palm positions along the way in at which the pre-shape is checked clear.
APPROACH_STEPS = 5
#: A hand point this close (m) to the object counts as touching it.
TOUCHING = 1e-3
#: How far (m) the open hand may back off the palm's site before the search gives up.
MAX_STANDOFF = 0.04
#: The parts of a finger that close on the object, and those of the palm.
FINGER_PARTS, PALM_PARTS = ("inner link", "outer link", "tip"), ("palm", "knuckle")


@dataclass(frozen=True)
class Wrap:
    """The hand closed on an object with its palm on it.

    Attributes
    ----------
    M_OH : Motor
        The palm frame H in the object frame O.
    joints : (7,) array
        Where the fingers stop: (spread, inner_1..3, outer_1..3), radians.
    q : (4,) array
        The motor command that drives them there (the hand's configuration q).
    q_open : (4,) array
        Each finger opened from its first touch until the whole finger stands
        ``clearance`` off the object with the palm anywhere on its way in (from
        ``approach`` m back along the palm's normal to on the object): the target angles
        of eq. 59 until the grasp is latched (``GraspTarget.q_reach``). Blending towards
        the wrap itself before the palm is on curls the fingers into the object's near
        side (at ε = 0.9, the palm 45 mm off, they pushed the box 12 mm).
    broken : (3,) bool array
        Which fingers' clutch broke away (their inner link touches).
    finger_contacts, finger_normals : (3, 3) arrays
        Per finger, the object's point where its last part touches (the tip or the outer
        link) and the outward normal there.
    finger_gaps : (3,) array
        How far (m) each finger's last part stands off the surface (at most TOUCHING).
    contacts, normals : (m, 3) arrays
        Every contact, on the object: the palm's, then per finger its inner link's (if
        it touches) and its last part's.
    parts : tuple of str
        The part of the hand at each contact ("palm", "knuckle", "inner link", ...).
    fingers : (m,) int array
        The finger (0, 1, 2) of each contact; -1 for the palm's.
    """

    M_OH: Motor
    joints: np.ndarray
    q: np.ndarray
    q_open: np.ndarray
    broken: np.ndarray
    finger_contacts: np.ndarray
    finger_normals: np.ndarray
    finger_gaps: np.ndarray
    contacts: np.ndarray
    normals: np.ndarray
    parts: tuple
    fingers: np.ndarray


class _HandOnObject:
    """Signed distances of the hand's parts to the object at the palm pose T (4x4)."""

    def __init__(self, kinematics: BarrettKinematics, distance: SurfaceDistance,
                 support: tuple[np.ndarray, float] | None) -> None:
        from .target import _hand_surface_table

        self.kinematics, self.distance, self.support = kinematics, distance, support
        self.local, self.frame, self.parts = _hand_surface_table(kinematics.params)
        inner_frames = np.unique(self.frame[self.parts == "inner link"])
        # Finger k's points: its inner link's frame, the outer link's and the tip's.
        self.finger_masks = [np.isin(self.frame, f + np.arange(3)) for f in inner_frames]
        self.palm_mask = np.isin(self.parts, PALM_PARTS)

    def gaps(self, T: np.ndarray, joints: np.ndarray, mask: np.ndarray, table: bool = True
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """For configurations (n, 7): the points (n, m, 3) in O of the ``mask``ed hand
        points, their signed distances (n, m) to the object (or, with ``table``, to the
        table where that is nearer: a finger stops at either) and the object's outward
        normals there (n, m, 3)."""
        from .target import _hand_frames, _placed

        frames = T @ _hand_frames(self.kinematics, joints)
        points = _placed(frames, self.local[mask], self.frame[mask])
        phi, normals = self.distance(points)
        if table and self.support is not None:
            up, height = self.support
            phi = np.minimum(phi, points @ up - height)
        return points, phi, normals


def _first_touch(gap, low: float, high: float) -> float | None:
    """The least angle in [low, high] where ``gap(angles) -> (n,)`` reaches 0 (scanned,
    then bisected), or None if it never does; ``low`` if it is 0 already there."""
    angles = np.linspace(low, high, STEPS)
    touching = gap(angles) <= 0
    if not touching.any():
        return None
    first = int(np.argmax(touching))
    if first == 0:
        return low
    a, b = angles[first - 1], angles[first]
    for _ in range(BISECTIONS):
        middle = 0.5 * (a + b)
        a, b = (a, middle) if gap(np.array([middle]))[0] <= 0 else (middle, b)
    return float(a)


def palm_pose(palm: PalmContact, axis: np.ndarray, hand: _HandOnObject,
              spread: float) -> tuple[np.ndarray, bool] | None:
    """Style 2's palm pose T_OH (4x4): z_H = −n(π1), x_H along ``axis`` (projected), the
    palm plate's centre on the site's touch point, backed off along z_H until the open hand
    is clear of the object; and whether the palm (plate or knuckles) then touches it.
    None if backing off MAX_STANDOFF does not clear it."""
    p = hand.kinematics.params
    z = -palm.normal
    x = axis - (axis @ z) * z
    if np.linalg.norm(x) < 1e-6:
        return None
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.stack([x, np.cross(z, x), z], axis=1)
    open_hand = np.array([[spread, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
    every = np.ones(len(hand.local), dtype=bool)

    def placed(standoff: float) -> np.ndarray:
        pose = T.copy()
        pose[:3, 3] = palm.touch - (p.palm_top + standoff) * z
        return pose

    def depth(standoff: float) -> float:
        return float(-hand.gaps(placed(standoff), open_hand, every)[1].min())

    low, high = 0.0, MAX_STANDOFF
    if depth(high) > 0:
        return None
    if depth(low) > 0:
        for _ in range(BISECTIONS):
            middle = 0.5 * (low + high)
            low, high = (middle, high) if depth(middle) > 0 else (low, middle)
        low = high
    T = placed(low)
    _, phi, _ = hand.gaps(T, open_hand, hand.palm_mask, table=False)
    return T, bool(phi.min() <= TOUCHING)


def _backed_off(T: np.ndarray, distance: float) -> np.ndarray:
    """The palm pose T moved ``distance`` back along its normal (−z_H)."""
    moved = T.copy()
    moved[:3, 3] -= distance * T[:3, 2]
    return moved


def wrap_fingers(kinematics: BarrettKinematics, T: np.ndarray, spread: float,
                 hand: _HandOnObject, clearance: float, approach: float) -> Wrap | str:
    """Close each finger at the palm pose T as the TorqueSwitch would (module docstring);
    a :class:`Wrap`, or why not."""
    p = kinematics.params
    joints = np.array([spread, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    q_open = np.array([spread, 0.0, 0.0, 0.0])
    broken = np.zeros(3, dtype=bool)
    for k in range(3):
        mask = hand.finger_masks[k]

        def configurations(inner, outer=None):
            c = np.tile(joints, (len(inner), 1))
            c[:, 1 + k] = inner
            c[:, 4 + k] = inner / 3 if outer is None else outer
            return c

        def coupled_gap(angles, pose=T):
            return hand.gaps(pose, configurations(angles), mask)[1].min(axis=-1)

        inner = _first_touch(coupled_gap, *p.inner_range)
        if inner is None:
            return f"with the palm on the object, finger {k + 1} closes without touching it"
        # The most closed angle clear with the palm on the object, then opened further
        # while it is not clear with the palm anywhere on its way in.
        opening = np.linspace(p.inner_range[0], inner, OPENING_STEPS)
        clear = np.flatnonzero(coupled_gap(opening) >= clearance)
        poses = [_backed_off(T, d) for d in np.linspace(0.0, approach, APPROACH_STEPS)[1:]]
        index = clear[-1] if len(clear) else 0
        while index > 0 and min(coupled_gap(opening[index:index + 1], pose)[0]
                                for pose in poses) < clearance:
            index -= 1
        q_open[1 + k] = opening[index]
        _, phi, _ = hand.gaps(T, configurations(np.array([inner])), mask)
        touching_part = hand.parts[mask][int(np.argmin(phi[0]))]
        outer = inner / 3
        if touching_part == "inner link":
            broken[k] = True
            outer_mask = mask & (hand.parts != "inner link")

            def outer_gap(angles):
                return hand.gaps(T, configurations(np.full(len(angles), inner), angles),
                                 outer_mask)[1].min(axis=-1)

            folded = _first_touch(outer_gap, inner / 3, p.outer_range[1])
            if folded is None:
                return (f"with the palm on the object, finger {k + 1}'s outer link folds to "
                        f"its limit without touching it")
            outer = folded
        joints[1 + k], joints[4 + k] = inner, outer
    command = command_for(joints)
    beyond = np.flatnonzero(command[1:] > p.inner_range[1] + 1e-9)
    if len(beyond):
        return (f"with the palm on the object, finger {beyond[0] + 1}'s motor command "
                f"{command[1 + beyond[0]]:.3f} rad is past the inner joint's limit "
                f"{p.inner_range[1]:.3f} rad")
    return _contacts(hand, T, joints, broken, q_open)


def _contacts(hand: _HandOnObject, T: np.ndarray, joints: np.ndarray, broken: np.ndarray,
              q_open: np.ndarray) -> Wrap | str:
    """The :class:`Wrap` at the stopped fingers: every part that touches the object,
    where; or why not (a finger stopped by the table instead)."""
    configuration = joints[None]
    contacts, normals, parts, fingers = [], [], [], []

    def touching(mask: np.ndarray, at_most: int, finger: int) -> float:
        """Record up to ``at_most`` touching points of the masked part, 1 cm apart; the
        part's least distance to the object."""
        points, phi, found = hand.gaps(T, configuration, mask, table=False)
        order = np.argsort(phi[0])
        chosen: list[int] = []
        for index in order[:at_most * 20]:
            if phi[0, index] > TOUCHING:
                break
            if all(np.linalg.norm(points[0, index] - points[0, j]) > 0.01 for j in chosen):
                chosen.append(int(index))
            if len(chosen) == at_most:
                break
        for index in chosen:
            contacts.append(points[0, index] - phi[0, index] * found[0, index])
            normals.append(found[0, index])
            parts.append(hand.parts[mask][index])
            fingers.append(finger)
        return float(phi[0].min())

    touching(hand.palm_mask, 4, -1)
    finger_contacts, finger_normals, gaps = np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(3)
    for k in range(3):
        mask = hand.finger_masks[k]
        if broken[k] and touching(mask & (hand.parts == "inner link"), 1, k) > TOUCHING:
            return f"with the palm on the object, finger {k + 1}'s inner link stops on the table"
        gaps[k] = touching(mask & (hand.parts != "inner link"), 1, k)
        if gaps[k] > TOUCHING:
            return f"with the palm on the object, finger {k + 1} stops on the table"
        finger_contacts[k], finger_normals[k] = contacts[-1], normals[-1]
    return Wrap(from_matrix(T), joints.copy(), command_for(joints), q_open, broken,
                finger_contacts, finger_normals, gaps, np.array(contacts), np.array(normals),
                tuple(str(part) for part in parts), np.array(fingers))


def wrapped_grasp(model: ObjectModel, wrap: Wrap, palm: PalmContact,
                  friction: float) -> GraspCandidate:
    """The style-2 grasp of ``wrap``: its fingers' contacts where their last parts touch;
    its forces, equilibrium and quality (:func:`~drake_grasp.grasping.quality.grasp_quality`)
    over every contact, the palm's and the links' too (the forces the non-negative least
    squares balance of them all, each finger's summed over its contacts)."""
    from .styles import _balance, _equilibrium, _evaluate
    from .target import _surface_params_near

    params = _surface_params_near(model, wrap.finger_contacts)
    contacts, normals = _evaluate(model, params)
    forces = _balance(model, wrap.contacts, wrap.normals)
    net_force, net_moment = _equilibrium(model, wrap.contacts, wrap.normals, forces)
    per_finger = np.array([forces[wrap.fingers == k].sum() for k in range(3)])
    quality = grasp_quality(wrap.contacts, wrap.normals, friction, model.center,
                            model.torque_scale)
    return GraspCandidate(2, params, contacts, normals, per_finger, net_force, net_moment,
                          quality, palm)

