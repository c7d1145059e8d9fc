"""GraspTargetLookup: the target of the grasp closest to the hand, for the object where
it is now (sec. 9: "the style of grasping is automatically chosen")."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from ..cga import to_matrix

#: Scales of the pose error ε (docs/conventions.md): ε² = (Δp/0.05 m)² + (Δθ/0.5 rad)².
POSITION_SCALE, ANGLE_SCALE = 0.05, 0.5


def pose_error(T_a, T_b, position_scale=POSITION_SCALE, angle_scale=ANGLE_SCALE):
    """ε between homogeneous transforms (..., 4, 4): sqrt((|Δp|/s_p)² + (Δθ/s_θ)²), Δθ the
    angle of the rotation between them. e^(-ε²) is 1 at the target and ≈ 0 far away."""
    dp = np.linalg.norm(T_a[..., :3, 3] - T_b[..., :3, 3], axis=-1)
    relative = np.einsum("...ji,...jk->...ik", T_a[..., :3, :3], T_b[..., :3, :3])
    cos = np.clip((np.trace(relative, axis1=-2, axis2=-1) - 1) / 2, -1, 1)
    return np.sqrt((dp / position_scale) ** 2 + (np.arccos(cos) / angle_scale) ** 2)


class GraspTargetLookup(LeafSystem):
    """Chooses among a table's grasp targets and reports the control law's error ε.

    Input ports
    -----------
    X_WO : abstract RigidTransform
        The (estimated) object pose.
    X_WH : abstract RigidTransform
        The hand's (palm frame W's) current pose.
    q : vector (4)
        The hand's configuration (not used for the choice; kept for the diagram).

    Output ports
    ------------
    style : vector (1)
        The chosen target's style (1, 2 or 3).
    X_WH_target, X_WH_pregrasp : abstract RigidTransform
        X_WO · X_OH and X_WO · X_OH_pregrasp of the chosen target.
    q_target : vector (4)
        Its configuration α_t (eq. 59).
    q_pregrasp : vector (4)
        Its pre-shape, α_a of eq. 59 (the target's spread, each finger opened until its
        tip stands ``PRESHAPE_CLEARANCE`` off its contact).
    error : vector (1)
        ε between X_WH and X_WH_target (see :func:`pose_error`).

    The choice (abstract state) is made at initialisation and every ``period`` s: the
    target whose hand pose is closest (smallest ε) to the current one, switching only when
    another is closer by more than ``hysteresis`` (in ε), unless the object has moved more
    than about ``replan_distance`` or turned more than about ``replan_angle`` since the
    last choice (their pose error, with those as the scales, exceeds 1), when the closest
    is taken afresh (fig. 17).

    With the object's ``symmetry``, every target also stands for its copies under the
    symmetries that keep the object standing as the targets were planned (O's z as near
    ``up`` as the group allows): the estimator may return any of the equivalent poses
    (a cylinder turned over, a box turned a quarter), and for a solid of revolution the
    copies spun about its axis (every ``360/spins`` degrees) let the hand take the grasp
    from the side it is on.
    """

    def __init__(self, table, period=0.01, hysteresis=0.25, replan_distance=0.02,
                 replan_angle=np.radians(10.0), symmetry=None, up=(0.0, 0.0, 1.0), spins=36):
        super().__init__()
        targets = list(table.targets)
        if not targets:
            raise ValueError(f"the target table of {table.object_name!r} has no feasible "
                             f"target: {table.reasons}")
        if not (period > 0 and hysteresis >= 0 and replan_distance > 0 and replan_angle > 0):
            raise ValueError("period, replan_distance and replan_angle must be > 0 and "
                             "hysteresis >= 0")
        self._styles = np.array([t.grasp.style for t in targets], dtype=float)
        self._T_OH = np.array([t.T_OH for t in targets])
        self._T_OH_pregrasp = np.array([to_matrix(t.M_OH_pregrasp) for t in targets])
        self._q = np.array([t.q for t in targets])
        self._q_pregrasp = np.array([t.q_pregrasp for t in targets])
        self._hysteresis = hysteresis
        self._replan = (replan_distance, replan_angle)
        self._symmetry = symmetry
        self._up = np.asarray(up, dtype=float) / np.linalg.norm(up)
        # The spins, as rotations about ``up`` (a sphere) or the symmetry axis, made once:
        # the lookup runs every tick.
        angles = 2 * np.pi * np.arange(int(spins)) / int(spins)
        spin_axis = (symmetry.axis if symmetry is not None and symmetry.kind == "axial"
                     else self._up)
        self._spins = [_turn(spin_axis, a) for a in angles]
        self.X_WO_input = self.DeclareAbstractInputPort(
            name="X_WO", model_value=AbstractValue.Make(RigidTransform()))
        self.X_WH_input = self.DeclareAbstractInputPort(
            name="X_WH", model_value=AbstractValue.Make(RigidTransform()))
        self.q_input = self.DeclareVectorInputPort(name="q", size=4)
        # State: (chosen index, X_WO at that choice, the symmetry S of O it is taken
        # through, both 4x4); index -1 before a choice.
        self._choice = self.DeclareAbstractState(AbstractValue.Make((-1, np.eye(4), np.eye(4))))
        self.DeclareInitializationUnrestrictedUpdateEvent(self.UpdateChoice)
        self.DeclarePeriodicUnrestrictedUpdateEvent(period_sec=period, offset_sec=0.0,
                                                    update=self.UpdateChoice)
        self.DeclareForcedUnrestrictedUpdateEvent(self.UpdateChoice)
        state = {self.abstract_state_ticket(self._choice)}
        object_pose = {self.input_port_ticket(self.X_WO_input.get_index())}
        hand_pose = {self.input_port_ticket(self.X_WH_input.get_index())}
        self.style_output = self.DeclareVectorOutputPort(
            name="style", size=1, calc=self.CalcStyle, prerequisites_of_calc=state)
        self.X_WH_target_output = self.DeclareAbstractOutputPort(
            name="X_WH_target", alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=self.CalcTarget, prerequisites_of_calc=state | object_pose)
        self.X_WH_pregrasp_output = self.DeclareAbstractOutputPort(
            name="X_WH_pregrasp", alloc=lambda: AbstractValue.Make(RigidTransform()),
            calc=self.CalcPregrasp, prerequisites_of_calc=state | object_pose)
        self.q_target_output = self.DeclareVectorOutputPort(
            name="q_target", size=4, calc=self.CalcQTarget, prerequisites_of_calc=state)
        self.q_pregrasp_output = self.DeclareVectorOutputPort(
            name="q_pregrasp", size=4, calc=self.CalcQPregrasp, prerequisites_of_calc=state)
        self.error_output = self.DeclareVectorOutputPort(
            name="error", size=1, calc=self.CalcError,
            prerequisites_of_calc=state | object_pose | hand_pose)

    def _poses(self, context):
        T_WO = self.X_WO_input.Eval(context).GetAsMatrix4()
        T_WH = self.X_WH_input.Eval(context).GetAsMatrix4()
        return T_WO, T_WH

    def equivalents(self, T_WO):
        """The symmetry transforms S (k, 4, 4) of O the targets are also taken through at
        the object pose T_WO (the identity alone without a symmetry)."""
        symmetry = self._symmetry
        if symmetry is None or symmetry.kind == "none":
            return np.eye(4)[None]
        R = T_WO[:3, :3]
        if symmetry.kind == "spherical":     # upright in the world, at every yaw
            rotations = [R.T @ spin for spin in self._spins]
        else:
            extras = symmetry.rotations
            standing = np.array([(R @ g @ [0.0, 0.0, 1.0]) @ self._up for g in extras])
            extras = extras[standing >= standing.max() - 1e-6]
            if symmetry.kind == "axial":
                rotations = [g @ spin for g in extras for spin in self._spins]
            else:
                rotations = list(extras)
        S = np.tile(np.eye(4), (len(rotations), 1, 1))
        S[:, :3, :3] = rotations
        S[:, :3, 3] = symmetry.center - np.array(rotations) @ symmetry.center
        return S

    def UpdateChoice(self, context, state):
        T_WO, T_WH = self._poses(context)
        index, T_WO_chosen, S_chosen = context.get_abstract_state(self._choice).get_value()
        S = self.equivalents(T_WO)
        # Every (symmetry, target) pair: errors (k, n).
        errors = pose_error(T_WO @ S[:, None] @ self._T_OH[None], T_WH)
        k, best = np.unravel_index(int(np.argmin(errors)), errors.shape)
        # Moved "substantially": the pose error with replan_distance and replan_angle as
        # the scales exceeds 1 (one of them is passed, or both nearly).
        moved = pose_error(T_WO, T_WO_chosen, *self._replan) > 1.0
        current = (pose_error(T_WO @ S_chosen @ self._T_OH[index], T_WH) if index >= 0
                   else np.inf)
        if index < 0 or moved or errors[k, best] < current - self._hysteresis:
            index, T_WO_chosen, S_chosen = int(best), T_WO, S[k]
        state.get_mutable_abstract_state(self._choice).set_value((index, T_WO_chosen, S_chosen))

    def _index(self, context):
        index = context.get_abstract_state(self._choice).get_value()[0]
        if index < 0:
            raise RuntimeError(
                "GraspTargetLookup has not chosen a target yet: its initialization event "
                "runs when a Simulator initializes (or call ExecuteForcedEvents(context))")
        return index

    def _frame(self, context):
        """X_WO · S of the choice: the object frame the chosen target is taken in."""
        T_WO, _ = self._poses(context)
        self._index(context)
        return T_WO @ context.get_abstract_state(self._choice).get_value()[2]

    def CalcStyle(self, context, output):
        output.SetAtIndex(0, self._styles[self._index(context)])

    def CalcTarget(self, context, output):
        output.set_value(RigidTransform(self._frame(context) @ self._T_OH[self._index(context)]))

    def CalcPregrasp(self, context, output):
        output.set_value(RigidTransform(self._frame(context)
                                        @ self._T_OH_pregrasp[self._index(context)]))

    def CalcQTarget(self, context, output):
        output.SetFromVector(self._q[self._index(context)])

    def CalcQPregrasp(self, context, output):
        output.SetFromVector(self._q_pregrasp[self._index(context)])

    def CalcError(self, context, output):
        _, T_WH = self._poses(context)
        target = self._frame(context) @ self._T_OH[self._index(context)]
        output.SetAtIndex(0, float(pose_error(target, T_WH)))

    def choice(self, context):
        """The chosen target's index in the table."""
        return self._index(context)


def _turn(axis, angle):
    """The rotation matrix of ``angle`` about unit ``axis``."""
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
