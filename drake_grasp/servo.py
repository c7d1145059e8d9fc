"""The receding-horizon servo of the palm and the fingers: every control tick, a
short-horizon quadratic program over the palm's next poses and the fingers' next joint
angles that follows the phase's path towards its goal
(:class:`~drake_grasp.policy.GraspPhases`) and the fingers' towards eq. 59's α_d
(:class:`~drake_grasp.policy.FingerLaw`), within speed, acceleration and joint limits,
and keeps the hand's parts clear of the object and the table.

The unknowns are the palm's displacements x_k = (dp_k, dθ_k), k = 1..N, from its
commanded pose T_0 = (R_0, p_0) now, and the fingers' dq_k from their commanded angles
q_c (spread, inner 1-3): the pose at step k is (exp(dθ_k) R_0, p_0 + dp_k), dθ_k a
rotation vector in the world (first order over a horizon of N control periods), the
fingers q_c + dq_k. With y_k = (x_k, dq_k) the problem is

    minimise   Σ_k |W (y_k - r_k)|² + e Σ_k |W (y_k - 2 y_(k-1) + y_(k-2))|²
               + ρ |s|² + λ Σ_j s_j
    subject to |y_k - y_(k-1)|_i ≤ c v_i dt + |u_o,i| dt      (each palm axis i: speed)
               |dq_k - dq_(k-1)|_i ≤ q̇_max,i dt               (each joint: speed)
               |x_k - 2 x_(k-1) + x_(k-2)|_i ≤ a_i dt²         (the palm's acceleration)
               q_min ≤ q_c + dq_k ≤ q_max                      (joint limits)
               φ_j + n_j · (dp_k + dθ_k × (p_j - p_0) + J_j (q_c - q + dq_k))
                   - k dt n_j · u_j + s_j ≥ m_j
               s ≥ 0,

with y_0 = 0 and y_(-1) = -(u, q̇_c) dt (u: the palm's commanded velocity now, q̇_c
the fingers' commanded rates; when the palm is faster than a new phase allows, its
speed bound falls from it at the acceleration limit). The fingers' reference is eq.
59's α_d reached at their top speed, q_c + clip(α_d - q_c, ±k q̇_max dt): the law
shapes their goal, the horizon how they get there. Without a finger goal (the paper's
law, or ``fingers: false``) dq is held at 0 and the fingers follow their law. r_k's
palm part is the reference: the straight screw of the phase's speed
(:func:`~drake_grasp.policy.screw_step`'s path) taken relative to the object, each step
carried at the goal's velocity by the object's predicted motion u_o
(:class:`~drake_grasp.perception.ObjectMotionFilter`) and then moving at the phase's
speed towards it; W = diag(1, 1, 1, L, ..., L) weighs a radian (of the palm's turn or
of a joint) as ``turn_length`` metres.
The keep-out rows take, for each part of the hand (the palm, the knuckles, each link and
tip), placed at the measured joint angles q, its point p_j nearest the object by the
signed distance φ of the target solve (:class:`~drake_grasp.objects.SurfaceDistance`,
linearised there with its outward normal n_j; u_j is the object's predicted velocity at
p_j; J_j = ∂p_j/∂q, by central differences of the parts' frames) and its lowest point
above the table's top (z = 0, normal e_z); of these the ``guarded`` nearest within
``activation`` get a row at every step. A part's margin m is ``clearance``, or less
where the phase's goal (the palm at its goal, the fingers at α_d) itself brings that
part nearer (the grasp's own contacts), but never below -``contact_tolerance``: m =
max(min(clearance, φ at the goal) - tol, -tol). From the latch on the palm follows the
straight screw and the fingers their law (the hand holds the object). The slacks s
make the problem always feasible; a plan that needed one (a part already inside its
margin) says how much, and a solve that fails carries the last plan on (or stays).

The program is built once with Drake's ``MathematicalProgram`` (in millimetres, for
OSQP's absolute tolerances) and each tick only its coefficients and bounds change; it is
solved with OSQP (or Clarabel), given the last plan's steps from its second on as its
initial guess (measured from the last start, so one step off; a failed solve commands that
guess, which can be two steps in one tick: no solve failed in the benchmarks).
Every tick's wall time is in its plan. A servo holds its program and a cache of the
hand's frames: one servo serves one simulation at a time.
"""

import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.solvers import (
    ClarabelSolver,
    MathematicalProgram,
    OsqpSolver,
    SolverOptions,
)
from scipy.spatial.transform import Rotation

from .fields import check, choice, number
from .grasping.target import _hand_frames, _hand_surface_table
from .hand import BarrettKinematics
from .objects import ParametricSurface
from .objects.distance import SurfaceDistance
from .policy import FingerConfig
from .vectors import cross

#: The problem's lengths are in millimetres (OSQP's tolerances are absolute).
SCALE = 1000.0
#: The hand's surface points are thinned to one per cube of this side (m) in their
#: part's frame. A dropped point is within the cube's diagonal (8.7 mm) of the one kept,
#: so an edge or a corner turned to the object can come up to that much nearer than the
#: rows hold its kept point; a face parallel to the object's surface keeps its distance.
POINT_SPACING = 0.005
#: The parts are placed anew when a joint angle has moved by more than this (rad): at
#: the links' reach (at most 0.15 m from their joint) it moves a point by 0.75 mm.
REPLACE_ANGLE = 0.005
#: The joint step (rad) of the central differences that give the parts' Jacobians.
JACOBIAN_STEP = 1e-5
#: Unknowns per step: the palm's six, the fingers' four.
PALM, JOINTS = 6, 4


@dataclass
class ServoConfig:
    """How the palm is servoed towards each phase's goal (:mod:`drake_grasp.servo`)."""

    #: "horizon": the receding-horizon program of :mod:`drake_grasp.servo`, clear of the
    #: object and the table; "straight": the phase's straight screw alone, as the paper's
    #: loop moves (nothing keeps the hand clear).
    planner: str = choice("horizon", ("horizon", "straight"))
    #: Whether the fingers are unknowns of the horizon before the latch (with the
    #: pre-shape finger law): false, they take eq. 59's own step and the horizon keeps
    #: clear of the object at their measured angles.
    fingers: bool = True
    #: Steps N of the horizon, each a control period.
    steps: int = number(10, low=2, high=50, integer=True)
    #: How far (m) the hand's parts keep from the object and the table, less
    #: ``contact_tolerance``, unless the phase's goal brings them nearer (the margin is
    #: max(min(clearance, the distance at the goal) - contact_tolerance,
    #: -contact_tolerance): 4 mm by default).
    clearance: float = number(0.005, low=0.0, high=0.05, unit="m")
    #: A goal's own contact may come this much (m) nearer than the goal puts it, and no
    #: part deeper than this into the object or the table, whatever the goal.
    contact_tolerance: float = number(0.001, low=0.0, high=0.01, unit="m")
    #: Parts nearer (m) than this to the object or the table get keep-out rows ...
    activation: float = number(0.04, low=0.0, low_open=True, high=0.2, unit="m")
    #: ... the nearest ``guarded`` of them (of the parts against the object and the
    #: parts against the table together), each at every step of the horizon.
    guarded: int = number(8, low=1, high=24, integer=True)
    #: Each axis's speed may reach this multiple of the phase's speed (to go round).
    speed_margin: float = number(1.5, low=1.0, high=5.0)
    #: The palm's largest acceleration, per axis: m/s² and rad/s².
    acceleration: float = number(3.0, low=0.0, low_open=True, high=100.0, unit="m/s²")
    angular_acceleration: float = number(20.0, low=0.0, low_open=True, high=1000.0,
                                         unit="rad/s²")
    #: The length (m) a radian of the palm's turn or of a joint weighs as in the cost.
    turn_length: float = number(0.1, low=0.0, low_open=True, high=10.0, unit="m")
    #: The weight e of the acceleration (effort) in the cost, against the path's.
    effort: float = number(1.0, low=0.0, high=1e4)
    #: The weight ρ of the keep-out slacks (per mm²), against the path's (per mm²): a
    #: reference that runs d mm into a margin is let in by about d / (1 + ρ); much larger
    #: weights leave OSQP short of convergence (1e4: 4000 iterations without it, with a
    #: part 3 mm inside its margin; 1e2: 175).
    slack_weight: float = number(100.0, low=1.0, high=1e6)
    #: The price λ of the keep-out slacks (per mm), an exact penalty on top of the
    #: weight: a part stays out of its margin (to OSQP's tolerance) unless keeping it
    #: there would cost the path more than λ per mm. The weight alone lets the fingers
    #: in by ~1.5 mm when their goal is inside the object (their 10 steps of reference
    #: pull against one slack per part); 300 holds them within 0.3 mm.
    slack_price: float = number(300.0, low=0.0, high=1e5)
    #: The QP solver, one that ships with Drake.
    solver: str = choice("osqp", ("osqp", "clarabel"))


@dataclass(frozen=True)
class Goal:
    """What a tick asks of the servo: move the palm towards ``T_WH_goal`` (4x4) at most
    ``max_distance`` (m) and ``max_angle`` (rad) a period along the straight screw, the
    goal moving with the object, and the fingers towards ``q_goal`` (4: eq. 59's α_d;
    None: the fingers are not the horizon's)."""

    T_WH_goal: np.ndarray
    max_distance: float
    max_angle: float
    q_goal: np.ndarray | None = None


@dataclass
class ServoPlan:
    """One solve: the palm's next commanded pose ``T_WH_next`` (4x4), the horizon's poses
    (N, 4, 4) and commanded joint angles ``joints`` (N, 4: the fingers' command held
    where they are not the horizon's), the wall time (s) of the whole tick (the
    reference, the hand's points and distances, the rows and OSQP), whether the solver
    succeeded, the largest slack used (m: 0 when every part kept its margin), and the
    solution (scaled) to warm-start the next solve from."""

    T_WH_next: np.ndarray
    poses: np.ndarray
    joints: np.ndarray
    solve_time: float
    success: bool
    slack: float
    solution: np.ndarray = field(repr=False)


def _turn(rotation: np.ndarray) -> np.ndarray:
    """The rotation matrix of a rotation vector (3,), by Rodrigues' formula (a tenth of
    SciPy's time on single 3x3 calls, which the servo makes by the dozen every tick)."""
    angle = float(np.sqrt(rotation @ rotation))
    if angle < 1e-12:
        return np.eye(3)
    k = rotation / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def _turns(rotations: np.ndarray) -> np.ndarray:
    """The rotation matrices (N, 3, 3) of rotation vectors (N, 3), as :func:`_turn`."""
    angle = np.linalg.norm(rotations, axis=-1)
    k = rotations / np.maximum(angle, 1e-300)[:, None]
    K = np.zeros(rotations.shape[:-1] + (3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -k[:, 2], k[:, 1], -k[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = k[:, 2], -k[:, 1], k[:, 0]
    return (np.eye(3) + np.sin(angle)[:, None, None] * K
            + (1.0 - np.cos(angle))[:, None, None] * (K @ K))


def _rotvec(R: np.ndarray) -> np.ndarray:
    """The rotation vector (3,) of a rotation matrix, the inverse of :func:`_turn`."""
    cosine = min(max((R[0, 0] + R[1, 1] + R[2, 2] - 1.0) / 2.0, -1.0), 1.0)
    angle = float(np.arccos(cosine))
    skew = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-6:
        return 0.5 * skew
    if angle < np.pi - 1e-4:
        return angle / (2.0 * np.sin(angle)) * skew
    return Rotation.from_matrix(R).as_rotvec()          # near a half turn


def displacement(T_0: np.ndarray, T: np.ndarray) -> np.ndarray:
    """x = (dp, dθ) (6,) that displaces T_0 (4x4) to T: T = (exp(dθ) R_0, p_0 + dp)."""
    return np.r_[T[:3, 3] - T_0[:3, 3], _rotvec(T[:3, :3] @ T_0[:3, :3].T)]


class HorizonServo:
    """The receding-horizon program of the module docstring, for one object.

    Parameters
    ----------
    config : ServoConfig
    period : float
        The control period dt (s).
    obj : ParametricSurface
        The object; an open surface has no inside, and only the table is kept clear.
    kinematics : BarrettKinematics, optional
    finger_speed : sequence of 4 floats, optional
        The fingers' top joint rates q̇_max (rad/s; FingerConfig's ``max_speed``).

    Examples
    --------
    >>> from drake_grasp.objects import make_object
    >>> servo = HorizonServo(ServoConfig(), 0.01, make_object("sphere"))
    >>> T_WO = np.eye(4); T_WO[2, 3] = 0.04                 # the sphere on the table
    >>> T_WH = np.eye(4); T_WH[:3, 3] = [0.0, -0.2, 0.1]    # the hand beside it
    >>> goal = T_WH.copy(); goal[1, 3] = -0.1
    >>> plan = servo.plan(T_WH, np.zeros(6), Goal(goal, 0.0015, 0.008), T_WO, np.zeros(6),
    ...                   np.zeros(4))
    >>> plan.success, round(float(plan.T_WH_next[1, 3] - T_WH[1, 3]), 4)
    (True, 0.0003)
    >>> closing = Goal(goal, 0.0015, 0.008, q_goal=np.array([0.0, 1.0, 1.0, 1.0]))
    >>> plan = servo.plan(T_WH, np.zeros(6), closing, T_WO, np.zeros(6), np.zeros(4))
    >>> round(float(np.diff(plan.joints[:, 1]).max()), 3)   # inner joints at 2 rad/s
    0.02
    """

    def __init__(self, config: ServoConfig, period: float, obj: ParametricSurface,
                 kinematics: BarrettKinematics | None = None,
                 finger_speed: list[float] | None = None) -> None:
        self.config = check(config, "servo")
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        self.period = float(period)
        self.kinematics = kinematics or BarrettKinematics()
        speed = np.asarray(FingerConfig().max_speed if finger_speed is None else finger_speed,
                           dtype=float)
        if speed.shape != (JOINTS,) or not np.all(speed > 0):
            raise ValueError(f"finger_speed must be 4 rates > 0 rad/s; got {finger_speed!r}")
        self._joint_step = SCALE * speed * self.period
        params = self.kinematics.params
        self._lower = np.asarray(params.lower_limits, dtype=float)
        self._upper = np.asarray(params.upper_limits, dtype=float)
        self.distance = SurfaceDistance(obj) if obj.closed else None
        local, frame, _ = _hand_surface_table(params)
        cells = np.floor(local / POINT_SPACING).astype(int)
        _, keep = np.unique(np.c_[frame, cells], axis=0, return_index=True)
        keep = np.sort(keep)                       # still sorted by part
        self._local, self._frame = local[keep], frame[keep]
        self.parts = int(self._frame.max()) + 1
        self._starts = np.searchsorted(self._frame, np.arange(self.parts))
        self._now: dict[str, np.ndarray] = {}
        self._at_goal: dict[str, np.ndarray] = {}
        self._build()

    def _build(self) -> None:
        """The program, its matrices fixed by the config: the cost's Hessian, the speed
        and acceleration rows; the keep-out rows' coefficients, the motion rows' and the
        joints' bounds change every solve."""
        N, config, dt = self.config.steps, self.config, self.period
        d = PALM + JOINTS
        n, m = d * N, self.config.guarded
        weights = np.tile(np.r_[np.ones(3), np.full(3 + JOINTS, config.turn_length)] ** 2, N)
        self._W = np.diag(weights)
        first = np.eye(n) - np.eye(n, k=-d)                          # y_k - y_(k-1)
        second = first @ first                                       # y_k - 2y_(k-1) + y_(k-2)
        self._effort_term = 2 * config.effort * second.T @ self._W   # of b, per c
        self._Q = 2 * (self._W + config.effort * second.T @ self._W @ second)
        self.prog = MathematicalProgram()
        self.y = self.prog.NewContinuousVariables(n, "y")
        self.s = self.prog.NewContinuousVariables(m, "s")
        self.prog.AddQuadraticCost(self._Q, np.zeros(n), self.y, is_convex=True)
        self._cost = self.prog.AddLinearCost(np.zeros(n), 0.0, self.y)
        self.prog.AddQuadraticCost(2 * config.slack_weight * np.eye(m),
                                   np.full(m, config.slack_price), self.s, is_convex=True)
        self._motion = self.prog.AddLinearConstraint(np.vstack([first, second]),
                                                     np.full(2 * n, -np.inf),
                                                     np.full(2 * n, np.inf), self.y)
        self._keep_out = self.prog.AddLinearConstraint(
            np.zeros((m * N, n + m)), np.full(m * N, -np.inf), np.full(m * N, np.inf),
            np.r_[self.y, self.s])
        joints = self.y.reshape(N, d)[:, PALM:].ravel()
        self._joints = self.prog.AddBoundingBoxConstraint(np.zeros(JOINTS * N),
                                                          np.zeros(JOINTS * N), joints)
        self.prog.AddBoundingBoxConstraint(0.0, np.inf, self.s)
        self.solver = OsqpSolver() if config.solver == "osqp" else ClarabelSolver()
        self.options = SolverOptions()
        if config.solver == "osqp":
            self.options.SetOption(OsqpSolver.id(), "eps_abs", 1e-3)    # 1 µm
            self.options.SetOption(OsqpSolver.id(), "eps_rel", 1e-3)
            self.options.SetOption(OsqpSolver.id(), "polishing", 0)
            # Adapt ρ every 25 iterations, not after a fraction of the setup's wall time
            # (OSQP's default), so that a run is the same every time.
            self.options.SetOption(OsqpSolver.id(), "adaptive_rho_interval", 25)
        acceleration = np.r_[np.full(3, config.acceleration),
                             np.full(3, config.angular_acceleration), np.full(JOINTS, np.inf)]
        self._acceleration = SCALE * np.tile(acceleration, N) * dt ** 2

    def _placed(self, q: np.ndarray, at_goal: bool = False) -> np.ndarray:
        """The parts' frames (F, 4, 4) in H at q (4), placed anew when q has moved by more
        than :data:`REPLACE_ANGLE` since they were last placed (the hand now, with their
        rates in q by central differences, and the hand at the goal kept apart)."""
        q = np.asarray(q, dtype=float)
        cache = self._at_goal if at_goal else self._now
        if cache and np.abs(q - cache["q"]).max() <= REPLACE_ANGLE:
            return cache["frames"]
        if at_goal:
            cache.update(q=q.copy(), frames=_hand_frames(self.kinematics, q))
            return cache["frames"]
        h = JACOBIAN_STEP * np.eye(JOINTS)
        frames = _hand_frames(self.kinematics, np.vstack([q, q + h, q - h]))
        cache.update(q=q.copy(), frames=frames[0],
                     rates=(frames[1:1 + JOINTS] - frames[1 + JOINTS:]) / (2 * JACOBIAN_STEP))
        return cache["frames"]

    def hand_points(self, T_WH: np.ndarray, q: np.ndarray, index: np.ndarray | None = None,
                    at_goal: bool = False) -> np.ndarray:
        """The hand's surface points (n, 3) in W, the palm at T_WH with the joint angles
        q (4): the points of the target solve's collision check, thinned to
        :data:`POINT_SPACING` (those of ``index`` alone if given; ``at_goal``: placed in
        the cache of the hand at its goal)."""
        chosen = slice(None) if index is None else index
        T = self._placed(q, at_goal)[self._frame[chosen]]              # (n, 4, 4)
        local = np.einsum("nij,nj->ni", T[:, :3, :3], self._local[chosen]) + T[:, :3, 3]
        return local @ T_WH[:3, :3].T + T_WH[:3, 3]

    def point_jacobians(self, T_WH: np.ndarray, q: np.ndarray, index: np.ndarray) -> np.ndarray:
        """∂p/∂q (k, 3, 4) in W of the hand points ``index`` (k,) of :meth:`hand_points`."""
        self._placed(q)
        rates = self._now["rates"][:, self._frame[index]]             # (4, k, 4, 4)
        local = (np.einsum("jkab,kb->jka", rates[..., :3, :3], self._local[index])
                 + rates[..., :3, 3])                                  # (4, k, 3) in H
        return np.einsum("ab,jkb->kaj", T_WH[:3, :3], local)

    def _nearest(self, values: np.ndarray) -> np.ndarray:
        """The index of the smallest value of each part (parts,); the points are sorted
        by part."""
        smallest = np.minimum.reduceat(values, self._starts)
        hits = np.flatnonzero(values == smallest[self._frame])
        return hits[np.searchsorted(self._frame[hits], np.arange(self.parts))]

    def _object_distance(self, points: np.ndarray,
                         T_WO: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """φ (n,) and the outward normals (n, 3, in W) of points (n, 3) in W."""
        if self.distance is None:
            return np.full(len(points), np.inf), np.zeros((len(points), 3))
        phi, normals = self.distance((points - T_WO[:3, 3]) @ T_WO[:3, :3])
        return phi, normals @ T_WO[:3, :3].T

    def plan(self, T_WH: np.ndarray, velocity: np.ndarray, goal: Goal, T_WO: np.ndarray,
             object_velocity: np.ndarray, q: np.ndarray,
             warm_start: np.ndarray | None = None, q_command: np.ndarray | None = None,
             q_rate: np.ndarray | None = None) -> ServoPlan:
        """Solve the horizon from the palm's commanded pose T_WH (4x4) and velocity
        (6: m/s and rad/s, as :func:`displacement` per second), towards ``goal``, the
        object at T_WO (4x4) moving at ``object_velocity`` (6: v, ω), the fingers
        measured at q (4) and commanded at ``q_command`` (4; q if None) moving at
        ``q_rate`` (4, rad/s; still if None); ``warm_start``: the last plan's
        ``solution``. The fingers are planned when ``config.fingers`` and the goal has a
        ``q_goal``."""
        start = time.perf_counter()
        config, N, dt = self.config, self.config.steps, self.period
        d = PALM + JOINTS
        n, m = d * N, config.guarded
        q = np.asarray(q, dtype=float)
        q_c = q if q_command is None else np.asarray(q_command, dtype=float)
        q_goal = goal.q_goal if config.fingers else None
        fingers = q_goal is not None
        R = SCALE * np.hstack([self.reference(T_WH, goal, T_WO, object_velocity),
                               self.joint_reference(q_c, q_goal)]).ravel()
        u = SCALE * np.r_[velocity,
                          np.zeros(JOINTS) if q_rate is None or not fingers else q_rate] * dt
        c = np.zeros(n)
        c[:d] = -u                                  # a_1 = y_1 - u dt (y_0 = 0)
        b = -2 * self._W @ R + self._effort_term @ c
        self._cost.evaluator().UpdateCoefficients(b)
        # Speed: each palm axis within c v dt (on top of the object's speed), or slowing
        # from u as fast as allowed; each joint within its top speed.
        limit = np.r_[np.full(3, goal.max_distance), np.full(3, goal.max_angle)]
        carried = np.abs(np.r_[object_velocity[:3], np.zeros(3)]) * dt
        limit = SCALE * (config.speed_margin * limit + carried)
        slowing = np.abs(u[:PALM])[None, :] - (np.arange(1, N + 1)[:, None]
                                               * self._acceleration[:PALM][None, :])
        speed = np.hstack([np.maximum(np.tile(np.maximum(limit, 1e-9), (N, 1)), slowing),
                           np.tile(self._joint_step, (N, 1))]).ravel()
        self._motion.evaluator().UpdateLowerBound(np.r_[-speed, -self._acceleration - c])
        self._motion.evaluator().UpdateUpperBound(np.r_[speed, self._acceleration - c])
        if fingers:
            low = np.minimum(SCALE * (self._lower - q_c), 0.0)
            high = np.maximum(SCALE * (self._upper - q_c), 0.0)
        else:
            low = high = np.zeros(JOINTS)
        self._joints.evaluator().UpdateLowerBound(np.tile(low, N))
        self._joints.evaluator().UpdateUpperBound(np.tile(high, N))
        A, lower = self._keep_out_rows(T_WH, goal.T_WH_goal, q if q_goal is None else q_goal,
                                       T_WO, object_velocity, q, q_c if fingers else q)
        self._keep_out.evaluator().UpdateCoefficients(A, lower, np.full(len(lower), np.inf))
        guess = None
        if warm_start is not None and len(warm_start) == n + m:
            # The last plan from its second step on (its steps are measured from the last
            # start, one step behind this one's), its last step held.
            guess = np.r_[warm_start[d:n], warm_start[n - d:n], warm_start[n:]]
        result = self.solver.Solve(self.prog, guess, self.options)
        success = bool(result.is_success())
        if success:
            solution = np.r_[result.GetSolution(self.y), result.GetSolution(self.s)]
        elif guess is not None:                     # the last plan, carried on
            solution = guess
        else:                                       # or stay
            solution = np.zeros(n + m)
        steps = solution[:n].reshape(N, d) / SCALE
        if not fingers:
            steps[:, PALM:] = 0.0
        poses = np.tile(T_WH, (N, 1, 1))
        poses[:, :3, 3] += steps[:, :3]
        poses[:, :3, :3] = _turns(steps[:, 3:PALM]) @ T_WH[:3, :3]
        joints = np.clip(q_c + steps[:, PALM:], self._lower, self._upper)
        return ServoPlan(poses[0], poses, joints, time.perf_counter() - start, success,
                         float(solution[n:].max(initial=0.0)) / SCALE, solution)

    def reference(self, T_WH: np.ndarray, goal: Goal, T_WO: np.ndarray,
                  object_velocity: np.ndarray) -> np.ndarray:
        """The palm's reference r_k (N, 6): the displacements from T_WH (4x4) of the
        straight screw's steps (:func:`~drake_grasp.policy.screw_step`'s path) towards the
        goal, relative to the object: each step is carried at the goal's velocity by the
        object's (v, ω), then moves at the phase's speed towards it (its orientation is
        the goal's now: over a horizon the object's turn is a fraction of a degree)."""
        N, dt = self.config.steps, self.period
        v, w = np.asarray(object_velocity[:3]), np.asarray(object_velocity[3:])
        goal_p = goal.T_WH_goal[:3, 3]
        drift = v + cross(w, goal_p - T_WO[:3, 3])       # the goal's velocity
        turn = _rotvec(T_WH[:3, :3].T @ goal.T_WH_goal[:3, :3])      # in the palm's frame
        angle = float(np.sqrt(turn @ turn))
        p, done = T_WH[:3, 3].copy(), 0.0                            # done: of the turn
        out = np.empty((N, 6))
        for k in range(N):
            p = p + dt * drift                       # carried with the object, and
            gap = goal_p + ((k + 1) * dt) * drift - p   # the phase's speed on top
            distance = float(np.sqrt(gap @ gap))
            fraction = min(1.0, goal.max_distance / max(distance, 1e-12),
                           goal.max_angle / max(angle * (1.0 - done), 1e-12))
            p = p + fraction * gap
            done += fraction * (1.0 - done)
            out[k, :3] = p - T_WH[:3, 3]
            out[k, 3:] = done * turn
        out[:, 3:] = out[:, 3:] @ T_WH[:3, :3].T                      # to the world's frame
        return out

    def joint_reference(self, q_command: np.ndarray, q_goal: np.ndarray | None) -> np.ndarray:
        """The fingers' reference (N, 4): from ``q_command`` towards eq. 59's α_d
        ``q_goal`` at each joint's top speed, q_c + clip(α_d - q_c, ±k q̇_max dt) - q_c
        (zeros without a goal)."""
        N = self.config.steps
        if q_goal is None:
            return np.zeros((N, JOINTS))
        target = np.clip(np.asarray(q_goal, dtype=float), self._lower, self._upper)
        reach = np.arange(1, N + 1)[:, None] * (self._joint_step / SCALE)[None, :]
        return np.clip(target - q_command, -reach, reach)

    def _gaps_at_goal(self, T_WH_goal: np.ndarray, q: np.ndarray, T_WO: np.ndarray,
                      parts: np.ndarray, on_object: np.ndarray) -> np.ndarray:
        """How near (m) each of ``parts`` (k,) comes to the object (where ``on_object``) or
        the table with the palm at the goal and the joints at q: the least over all the
        part's points, which need not be the point nearest now (a link sliding along a
        slope to its grasp)."""
        ends = np.r_[self._starts[1:], len(self._frame)]
        index = np.concatenate([np.arange(int(self._starts[part]), int(ends[part]))
                                for part in parts])
        sizes = ends[parts] - self._starts[parts]
        points = self.hand_points(T_WH_goal, q, index, at_goal=True)
        first = np.r_[0, np.cumsum(sizes)[:-1]]
        object_side = np.repeat(on_object, sizes)
        gap = points[:, 2].copy()
        if object_side.any():
            gap[object_side] = self._object_distance(points[object_side], T_WO)[0]
        return np.minimum.reduceat(gap, first)

    def _keep_out_rows(self, T_WH: np.ndarray, T_WH_goal: np.ndarray, q_goal: np.ndarray,
                       T_WO: np.ndarray, object_velocity: np.ndarray, q: np.ndarray,
                       q_command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The keep-out rows (A (guarded N, n + guarded), lower bounds): of the parts
        (placed at the measured q, within :data:`REPLACE_ANGLE`) nearer than ``activation`` to the object (the nearest
        point of each) or to the table (the lowest), the ``guarded`` nearest, each at
        every step, their margins from the hand at its goal (the palm at T_WH_goal, the
        joints at q_goal); the rows left over (and every row without keep-out) are
        free."""
        config, N, dt = self.config, self.config.steps, self.period
        d = PALM + JOINTS
        n, m, parts = d * N, config.guarded, self.parts
        A = np.zeros((m * N, n + m))
        lower = np.full(m * N, -np.inf)
        points = self.hand_points(T_WH, q)
        phi, normals = self._object_distance(points, T_WO)
        nearest, lowest = self._nearest(phi), self._nearest(points[:, 2])
        index = np.r_[nearest, lowest]
        gap = np.r_[phi[nearest], points[lowest, 2]]
        chosen = np.argsort(gap)[:m]
        chosen = chosen[gap[chosen] < config.activation]
        if not len(chosen):
            return A, lower
        on_object = chosen < parts
        index, gap = index[chosen], gap[chosen]
        normal = np.where(on_object[:, None], np.r_[normals[nearest], np.zeros((parts, 3))][chosen],
                          [0.0, 0.0, 1.0])
        gap_at_goal = self._gaps_at_goal(T_WH_goal, q_goal, T_WO, self._frame[index], on_object)
        margin = np.maximum(np.minimum(config.clearance, gap_at_goal) - config.contact_tolerance,
                            -config.contact_tolerance)
        joint_row = np.einsum("ka,kaj->kj", normal, self.point_jacobians(T_WH, q, index))
        row = np.hstack([normal, cross(points[index] - T_WH[:3, 3], normal),
                         joint_row])                                               # (k, d)
        # The object moves under a point on it: its normal's share of that motion.
        v, w = np.asarray(object_velocity[:3]), np.asarray(object_velocity[3:])
        rate = np.where(on_object, np.sum(normal * (v + cross(w, points[index] - T_WO[:3, 3])),
                                          axis=1), 0.0)
        # The parts are placed where their frames were last placed (within REPLACE_ANGLE
        # of the measured angles), the fingers' steps taken from the commanded ones.
        lead = joint_row @ (np.asarray(q_command, dtype=float) - self._now["q"])
        k = len(chosen)
        block = A.reshape(N, m, n + m)
        for step in range(N):
            block[step, :k, d * step:d * step + d] = row
        block[:, np.arange(k), n + np.arange(k)] = 1.0
        steps = np.arange(1, N + 1) * dt
        bound = SCALE * (margin - gap - lead + steps[:, None] * rate[None, :])   # (N, k)
        lower.reshape(N, m)[:, :k] = bound
        return A, lower

__all__ = ["ServoConfig", "HorizonServo", "ServoPlan", "Goal", "displacement",
           "SCALE", "POINT_SPACING", "REPLACE_ANGLE", "JACOBIAN_STEP"]
