"""The receding-horizon servo of the palm: every control tick, a short-horizon quadratic
program over the palm's next poses that follows the phase's path towards its goal
(:class:`~drake_grasp.policy.GraspPhases`), within speed and acceleration limits, and
keeps the hand's parts clear of the object and the table.

The unknowns are the palm's displacements x_k = (dp_k, dθ_k), k = 1..N, from its
commanded pose T_0 = (R_0, p_0) now: the pose at step k is (exp(dθ_k) R_0, p_0 + dp_k),
dθ_k a rotation vector in the world (first order over a horizon of N control periods).
The problem is

    minimise   Σ_k |W (x_k - r_k)|² + e Σ_k |W (x_k - 2 x_(k-1) + x_(k-2))|² + ρ |s|²
    subject to |x_k - x_(k-1)|_i ≤ c v_i dt + |u_o,i| dt      (each axis i: speed)
               |x_k - 2 x_(k-1) + x_(k-2)|_i ≤ a_i dt²         (acceleration)
               φ_j + n_j · (dp_k + dθ_k × (p_j - p_0)) - k dt n_j · u_j + s_j ≥ m_j
               s ≥ 0,

with x_0 = 0 and x_(-1) = -u dt (u: the palm's commanded velocity now; when it is
faster than a new phase allows, the speed bound falls from it at the acceleration
limit). r_k is the reference: the straight screw of the phase's speed
(:func:`~drake_grasp.policy.screw_step`'s path) taken relative to the object, each step
carried at the goal's velocity by the object's predicted motion u_o
(:class:`~drake_grasp.perception.ObjectMotionFilter`) and then moving at the phase's
speed towards it; W = diag(1, 1, 1, L, L, L) weighs a radian as ``turn_length`` metres.
The keep-out rows take, for each part of the hand (the palm, the knuckles, each link and
tip), its point p_j nearest the object by the signed distance φ of the target solve
(:class:`~drake_grasp.objects.SurfaceDistance`, linearised there with its outward normal
n_j; u_j is the object's predicted velocity at p_j) and its lowest point above the
table's top (z = 0, normal e_z); of these the ``guarded`` nearest within ``activation``
get a row at every step. A part's margin m is ``clearance``, or less where the phase's
goal itself brings that point nearer (the grasp's own contacts), but never below
-``contact_tolerance``: m = max(min(clearance, φ at the goal) - tol, -tol). From the
latch on the palm follows the straight screw (the hand holds the object). The slacks s
make the problem always feasible; a plan that needed one (a part already inside its
margin) says how much, and a solve that fails carries the last plan on (or stays).

The program is built once with Drake's ``MathematicalProgram`` (in millimetres, for
OSQP's absolute tolerances) and each tick only its coefficients change; it is solved
with OSQP (or Clarabel), given the last plan's steps from its second on as its initial
guess (measured from the last start, so one step off; a failed solve commands that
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


@dataclass
class ServoConfig:
    """How the palm is servoed towards each phase's goal (:mod:`drake_grasp.servo`)."""

    #: "horizon": the receding-horizon program of :mod:`drake_grasp.servo`, clear of the
    #: object and the table; "straight": the phase's straight screw alone, as the paper's
    #: loop moves (nothing keeps the hand clear).
    planner: str = choice("horizon", ("horizon", "straight"))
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
    #: The length (m) a radian of turn weighs as in the cost.
    turn_length: float = number(0.1, low=0.0, low_open=True, high=10.0, unit="m")
    #: The weight e of the acceleration (effort) in the cost, against the path's.
    effort: float = number(1.0, low=0.0, high=1e4)
    #: The weight ρ of the keep-out slacks (per mm²), against the path's (per mm²): a
    #: reference that runs d mm into a margin is let in by about d / (1 + ρ); much larger
    #: weights leave OSQP short of convergence (1e4: 4000 iterations without it, with a
    #: part 3 mm inside its margin; 1e2: 175).
    slack_weight: float = number(100.0, low=1.0, high=1e6)
    #: The QP solver, one that ships with Drake.
    solver: str = choice("osqp", ("osqp", "clarabel"))


@dataclass(frozen=True)
class Goal:
    """What a tick asks of the servo: move towards ``T_WH_goal`` (4x4) at most
    ``max_distance`` (m) and ``max_angle`` (rad) a period along the straight screw, the
    goal moving with the object."""

    T_WH_goal: np.ndarray
    max_distance: float
    max_angle: float


@dataclass
class ServoPlan:
    """One solve: the palm's next commanded pose ``T_WH_next`` (4x4), the horizon's poses
    (N, 4, 4), the wall time (s) of the whole tick (the reference, the hand's points and
    distances, the rows and OSQP), whether the solver succeeded, the largest slack
    used (m: 0 when every part kept its margin), and the solution (scaled) to warm-start
    the next solve from."""

    T_WH_next: np.ndarray
    poses: np.ndarray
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
    """

    def __init__(self, config: ServoConfig, period: float, obj: ParametricSurface,
                 kinematics: BarrettKinematics | None = None) -> None:
        self.config = check(config, "servo")
        if not period > 0:
            raise ValueError(f"period must be > 0 s; got {period!r}")
        self.period = float(period)
        self.kinematics = kinematics or BarrettKinematics()
        self.distance = SurfaceDistance(obj) if obj.closed else None
        local, frame, _ = _hand_surface_table(self.kinematics.params)
        cells = np.floor(local / POINT_SPACING).astype(int)
        _, keep = np.unique(np.c_[frame, cells], axis=0, return_index=True)
        keep = np.sort(keep)                       # still sorted by part
        self._local, self._frame = local[keep], frame[keep]
        self.parts = int(self._frame.max()) + 1
        self._starts = np.searchsorted(self._frame, np.arange(self.parts))
        self._frames_q: np.ndarray | None = None
        self._frames = np.empty(0)
        self._build()

    def _build(self) -> None:
        """The program, its matrices fixed by the config: the cost's Hessian, the speed
        and acceleration rows; the keep-out rows' coefficients change every solve."""
        N, config, dt = self.config.steps, self.config, self.period
        n, m = 6 * N, self.config.guarded
        weights = np.tile(np.r_[np.ones(3), np.full(3, config.turn_length)] ** 2, N)
        self._W = np.diag(weights)
        first = np.eye(n) - np.eye(n, k=-6)                          # x_k - x_(k-1)
        second = first @ first                                       # x_k - 2x_(k-1) + x_(k-2)
        self._effort_term = 2 * config.effort * second.T @ self._W   # of b, per c
        self._Q = 2 * (self._W + config.effort * second.T @ self._W @ second)
        self.prog = MathematicalProgram()
        self.x = self.prog.NewContinuousVariables(n, "x")
        self.s = self.prog.NewContinuousVariables(m, "s")
        self._cost = self.prog.AddQuadraticCost(self._Q, np.zeros(n), self.x, is_convex=True)
        self.prog.AddQuadraticCost(2 * config.slack_weight * np.eye(m), np.zeros(m), self.s,
                                   is_convex=True)
        self._motion = self.prog.AddLinearConstraint(np.vstack([first, second]),
                                                     np.full(2 * n, -np.inf),
                                                     np.full(2 * n, np.inf), self.x)
        self._keep_out = self.prog.AddLinearConstraint(
            np.zeros((m * N, n + m)), np.full(m * N, -np.inf), np.full(m * N, np.inf),
            np.r_[self.x, self.s])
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
                             np.full(3, config.angular_acceleration)]
        self._acceleration = SCALE * np.tile(acceleration, N) * dt ** 2

    def hand_points(self, T_WH: np.ndarray, q: np.ndarray,
                    index: np.ndarray | None = None) -> np.ndarray:
        """The hand's surface points (n, 3) in W, the palm at T_WH with the joint angles
        q (4): the points of the target solve's collision check, thinned to
        :data:`POINT_SPACING` (those of ``index`` alone if given)."""
        q = np.asarray(q, dtype=float)
        if self._frames_q is None or np.abs(q - self._frames_q).max() > REPLACE_ANGLE:
            self._frames, self._frames_q = _hand_frames(self.kinematics, q), q.copy()
        chosen = slice(None) if index is None else index
        T = self._frames[self._frame[chosen]]                          # (n, 4, 4)
        local = np.einsum("nij,nj->ni", T[:, :3, :3], self._local[chosen]) + T[:, :3, 3]
        return local @ T_WH[:3, :3].T + T_WH[:3, 3]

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
             warm_start: np.ndarray | None = None) -> ServoPlan:
        """Solve the horizon from the palm's commanded pose T_WH (4x4) and velocity
        (6: m/s and rad/s, as :func:`displacement` per second), towards ``goal``, the
        object at T_WO (4x4) moving at ``object_velocity`` (6: v, ω), the fingers at
        q (4); ``warm_start``: the last plan's ``solution``."""
        start = time.perf_counter()
        config, N, dt = self.config, self.config.steps, self.period
        n, m = 6 * N, config.guarded
        R = SCALE * self.reference(T_WH, goal, T_WO, object_velocity).ravel()
        u = SCALE * np.asarray(velocity, dtype=float) * dt
        c = np.zeros(n)
        c[:6] = -u                                  # a_1 = x_1 - u dt (x_0 = 0)
        b = -2 * self._W @ R + self._effort_term @ c
        self._cost.evaluator().UpdateCoefficients(self._Q, b)
        # Speed: each axis within c v dt (on top of the object's speed), or slowing from
        # u as fast as allowed.
        limit = np.r_[np.full(3, goal.max_distance), np.full(3, goal.max_angle)]
        carried = np.abs(np.r_[object_velocity[:3], np.zeros(3)]) * dt
        limit = SCALE * (config.speed_margin * limit + carried)
        slowing = np.abs(u)[None, :] - (np.arange(1, N + 1)[:, None]
                                        * self._acceleration[:6][None, :])
        speed = np.maximum(np.tile(np.maximum(limit, 1e-9), (N, 1)), slowing).ravel()
        self._motion.evaluator().UpdateLowerBound(np.r_[-speed, -self._acceleration - c])
        self._motion.evaluator().UpdateUpperBound(np.r_[speed, self._acceleration - c])
        A, lower = self._keep_out_rows(T_WH, goal, T_WO, object_velocity, q)
        self._keep_out.evaluator().UpdateCoefficients(A, lower, np.full(len(lower), np.inf))
        guess = None
        if warm_start is not None and len(warm_start) == n + m:
            # The last plan from its second step on (its steps are measured from the last
            # start, one step behind this one's), its last step held.
            guess = np.r_[warm_start[6:n], warm_start[n - 6:n], warm_start[n:]]
        result = self.solver.Solve(self.prog, guess, self.options)
        success = bool(result.is_success())
        if success:
            solution = np.r_[result.GetSolution(self.x), result.GetSolution(self.s)]
        elif guess is not None:                     # the last plan, carried on
            solution = guess
        else:                                       # or stay
            solution = np.zeros(n + m)
        steps = solution[:n].reshape(N, 6) / SCALE
        poses = np.tile(T_WH, (N, 1, 1))
        poses[:, :3, 3] += steps[:, :3]
        poses[:, :3, :3] = _turns(steps[:, 3:]) @ T_WH[:3, :3]
        return ServoPlan(poses[0], poses, time.perf_counter() - start, success,
                         float(solution[n:].max(initial=0.0)) / SCALE, solution)

    def reference(self, T_WH: np.ndarray, goal: Goal, T_WO: np.ndarray,
                  object_velocity: np.ndarray) -> np.ndarray:
        """The reference r_k (N, 6): the displacements from T_WH (4x4) of the straight
        screw's steps (:func:`~drake_grasp.policy.screw_step`'s path) towards the goal,
        relative to the object: each step is carried at the goal's velocity by the
        object's (v, ω), then moves at the phase's speed towards it (its orientation is
        the goal's now: over a horizon the object's turn is a fraction of a degree)."""
        N, dt = self.config.steps, self.period
        v, w = np.asarray(object_velocity[:3]), np.asarray(object_velocity[3:])
        goal_p = goal.T_WH_goal[:3, 3]
        drift = v + np.cross(w, goal_p - T_WO[:3, 3])       # the goal's velocity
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

    def _gaps_at_goal(self, T_WH_goal: np.ndarray, q: np.ndarray, T_WO: np.ndarray,
                      parts: np.ndarray, on_object: np.ndarray) -> np.ndarray:
        """How near (m) each of ``parts`` (k,) comes to the object (where ``on_object``) or
        the table with the palm at the goal: the least over all the part's points, which
        need not be the point nearest now (a link sliding along a slope to its grasp)."""
        out = np.empty(len(parts))
        for k, (part, object_side) in enumerate(zip(parts, on_object)):
            end = self._starts[part + 1] if part + 1 < self.parts else len(self._frame)
            points = self.hand_points(T_WH_goal, q, np.arange(self._starts[part], end))
            out[k] = (self._object_distance(points, T_WO)[0].min() if object_side
                      else points[:, 2].min())
        return out

    def _keep_out_rows(self, T_WH: np.ndarray, goal: Goal, T_WO: np.ndarray,
                       object_velocity: np.ndarray,
                       q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The keep-out rows (A (guarded N, n + guarded), lower bounds): of the parts
        nearer than ``activation`` to the object (the nearest point of each) or to the
        table (the lowest), the ``guarded`` nearest, each at every step; the rows left
        over (and every row without keep-out) are free."""
        config, N, dt = self.config, self.config.steps, self.period
        n, m, parts = 6 * N, config.guarded, self.parts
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
        gap_at_goal = self._gaps_at_goal(goal.T_WH_goal, q, T_WO, self._frame[index], on_object)
        margin = np.maximum(np.minimum(config.clearance, gap_at_goal) - config.contact_tolerance,
                            -config.contact_tolerance)
        row = np.hstack([normal, np.cross(points[index] - T_WH[:3, 3], normal)])   # (k, 6)
        # The object moves under a point on it: its normal's share of that motion.
        v, w = np.asarray(object_velocity[:3]), np.asarray(object_velocity[3:])
        rate = np.where(on_object, np.sum(normal * (v + np.cross(w, points[index] - T_WO[:3, 3])),
                                          axis=1), 0.0)
        k = len(chosen)
        block = A.reshape(N, m, n + m)
        for step in range(N):
            block[step, :k, 6 * step:6 * step + 6] = row
        block[:, np.arange(k), n + np.arange(k)] = 1.0
        steps = np.arange(1, N + 1) * dt
        bound = SCALE * (margin - gap + steps[:, None] * rate[None, :])         # (N, k)
        lower.reshape(N, m)[:, :k] = bound
        return A, lower


__all__ = ["ServoConfig", "HorizonServo", "ServoPlan", "Goal", "displacement",
           "SCALE", "POINT_SPACING", "REPLACE_ANGLE"]
