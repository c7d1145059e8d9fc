"""Run one closed-loop grasp (sec. 9) and judge it: ``run_grasp(scenario=...)`` →
:class:`~drake_grasp.result.GraspResult`.

Whatever Drake raises during the simulation (an error, or an assertion that pydrake
turns into SystemExit) ends the run, not the program: the result says where it stopped
(``completed`` false, ``failure``) and keeps what was logged until then.
"""

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import Context

from .closed_loop import ClosedLoop, build_closed_loop, release, set_initial_state
from .config import Scenario
from .hold_test import HoldTestRecord
from .policy import Phase
from .result import CONTACT_FORCE, GraspResult, judge
from .systems.callbacks import timed

#: The section of a run's :class:`~drake_grasp.systems.callbacks.CallbackTimes` that holds
#: the simulator's own time: the plant, its contact, the framework, and the C++ systems.
ADVANCE = "Simulator.AdvanceTo (Drake's C++)"


def _object_contact_forces(loop: ClosedLoop, context: Context) -> tuple[float, float]:
    """Sums of the contact force magnitudes (N) on the object now: from everything, and
    from the hand's bodies alone."""
    plant, body = loop.parts.plant, loop.parts.object_body
    results = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(context))
    inspector = loop.parts.scene_graph.model_inspector()
    hand = set(plant.GetBodyIndices(loop.parts.hand))
    total = from_hand = 0.0
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        bodies = {plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index()
                  for g in (surface.id_M(), surface.id_N())}
        if body.index() in bodies:
            force = float(np.linalg.norm(info.F_Ac_W().translational()))
            total += force
            from_hand += force if bodies & hand else 0.0
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        bodies = {info.bodyA_index(), info.bodyB_index()}
        if body.index() in bodies:
            force = float(np.linalg.norm(info.contact_force()))
            total += force
            from_hand += force if bodies & hand else 0.0
    return total, from_hand


def run_grasp(*, scenario: Scenario, meshcat: Meshcat | None = None,
              record: str | Path | None = None,
              progress: Callable[[str], Any] | None = print, step: float = 0.1,
              max_wall_time: float | None = None) -> GraspResult:
    """Simulate ``scenario`` until the grasp is done (or its ``duration``).

    Parameters
    ----------
    scenario : Scenario
    meshcat : Meshcat, optional
        Draw it there (needed for ``record``; started if not given).
    record : path, optional
        Write a self-contained Meshcat HTML recording of the whole run here.
    progress : callable or None
        Gets a one-line report about once a simulated second.
    step : float
        Seconds of simulated time between the checks of the grasp (and the 0.1 s logs).
    max_wall_time : float, optional
        Stop the run once it has taken this many seconds (``completed`` false, reason
        "timed out"); no limit by default.

    Returns
    -------
    GraspResult
    """
    if record and meshcat is None:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
    loop = build_closed_loop(scenario, meshcat)
    try:
        return _simulate(loop, scenario, meshcat, record, progress, step, max_wall_time)
    finally:
        release(loop)                       # the diagram is freed with its last reference


def _simulate(loop: ClosedLoop, scenario: Scenario, meshcat: Meshcat | None,
              record: str | Path | None, progress: Callable[[str], Any] | None,
              step: float, max_wall_time: float | None) -> GraspResult:
    """Run the built ``loop`` of ``scenario`` and judge the grasp (see run_grasp)."""
    plant, sequencer, lookup = loop.parts.plant, loop.control.sequencer, loop.control.lookup
    estimator, body = loop.perception.estimator, loop.parts.object_body
    context = loop.diagram.CreateDefaultContext()
    set_initial_state(loop, context, scenario)
    simulator = Simulator(loop.diagram, context)
    ApplySimulatorConfig(scenario.simulator, simulator)
    plant_context = plant.GetMyContextFromRoot(context)
    sequencer_context = sequencer.GetMyContextFromRoot(context)
    estimator_context = estimator.GetMyContextFromRoot(context)
    lookup_context = lookup.GetMyContextFromRoot(context)
    object_pose = loop.perception.object_pose
    object_pose_context = object_pose.get_system().GetMyContextFromRoot(context)
    if loop.visualizer is not None:         # the live page keeps the run as a replay
        loop.visualizer.StartRecording()
    start = time.perf_counter()
    symmetry, centre = loop.obj.symmetry, estimator.estimator.model.center
    T_WO_start = plant.EvalBodyPoseInWorld(plant_context, body).GetAsMatrix4()
    T_WO = T_WO_start
    disturbances = sorted(scenario.disturbances, key=lambda d: d.time)
    pose_error: tuple[float, float] | None = None
    hold_start, slip = None, 0.0
    tester = loop.hold_test                 # the force system, if the scenario has a test
    test = HoldTestRecord(scenario.hold_test, centre) if tester is not None else None
    tester_context = tester.GetMyContextFromRoot(context) if tester is not None else None
    ever_found, fallen, tilt = False, 0.0, 0.0
    errors_over_time: list = []
    poses_over_time: list = []
    forces_over_time: list = []
    phase, failure, timed_out = Phase.WAIT, "", False
    grasp_time: float | None = None
    lift_at_hold: float | None = None
    t, next_report = 0.0, 0.0
    try:
        simulator.Initialize()
        while t < scenario.duration - 1e-9:
            t = min(t + step, scenario.duration)
            with timed(ADVANCE):           # Drake's own time, when timed (CallbackTimes)
                while disturbances and disturbances[0].time <= t:   # each at its own time
                    simulator.AdvanceTo(max(disturbances[0].time, context.get_time()))
                    _move_object(loop, plant_context, disturbances.pop(0).offset)
                simulator.AdvanceTo(t)
            phase = sequencer.phase(sequencer_context)
            T_WO = plant.EvalBodyPoseInWorld(plant_context, body).GetAsMatrix4()
            T_WH = plant.EvalBodyPoseInWorld(plant_context, loop.parts.palm).GetAsMatrix4()
            estimate = estimator.last_estimate(estimator_context)
            # The pose the controllers use: the estimate, or relative to the seen hand.
            T_WO_estimated = (object_pose.Eval(object_pose_context).GetAsMatrix4()
                              if estimate is not None and estimate.found else None)
            if T_WO_estimated is not None:
                ever_found = True
                angle, distance = symmetry.difference(T_WO_estimated, T_WO)
                errors_over_time.append((t, 1e3 * distance, np.degrees(angle)))
            poses_over_time.append(np.r_[t, _centre(T_WO, symmetry.center), np.full(3, np.nan)
                                         if T_WO_estimated is None
                                         else _centre(T_WO_estimated, symmetry.center)])
            forces_over_time.append((t, *_object_contact_forces(loop, context)))
            if phase >= Phase.CLOSE and grasp_time is None:
                grasp_time = t
            if phase < Phase.TEST or test is None:   # below the table's top z = 0 (the
                # hold test may fling it, which fails the test, not the grasp before it)
                fallen = max(fallen, -_centre(T_WO, centre)[2])
            if phase < Phase.CLOSE:
                tilt = max(tilt, float(np.arccos(np.clip(T_WO[:3, 2] @ T_WO_start[:3, 2], -1, 1))))
            if phase >= Phase.CLOSE and pose_error is None and errors_over_time:
                pose_error = errors_over_time[-1][1:]    # the last estimate found before it
            if phase == Phase.HOLD or (phase == Phase.DONE and test is None):
                in_palm = np.linalg.solve(T_WH, T_WO)      # the object in the palm frame
                centre_in_palm = in_palm[:3, :3] @ centre + in_palm[:3, 3]
                if hold_start is None:
                    hold_start = centre_in_palm
                slip = max(slip, float(np.linalg.norm(centre_in_palm - hold_start)))
                if test is not None:          # the test measures from the hold's end,
                    test.start = in_palm      # and the grasp is judged there
                    lift_at_hold = float(T_WO[2, 3] - T_WO_start[2, 3])
            if tester is not None and test is not None and phase >= Phase.TEST:
                elapsed = tester.elapsed(tester_context)
                if np.isfinite(elapsed):
                    test.add(elapsed, np.linalg.solve(T_WH, T_WO))
            if progress is not None and t >= next_report - 1e-9:
                epsilon = lookup.epsilon_output.Eval(lookup_context)[0]
                # Once latched, the fingers no longer read ε (the object is in the hand).
                gap = "latched   " if phase >= Phase.CLOSE else f"ε = {epsilon:5.2f}"
                progress(f"  t = {t:4.1f} s  {phase.label:<8} {gap}  object z = "
                         f"{T_WO[2, 3]:6.3f} m  estimate "
                         f"{'found' if T_WO_estimated is not None else 'not found'}")
                next_report += 1.0
            if phase == Phase.DONE:
                break
            if max_wall_time is not None and time.perf_counter() - start > max_wall_time:
                timed_out = True
                failure = (f"timed out after {max_wall_time:g} s of wall time, in the "
                           f"{phase.label} phase at t = {t:.3f} s")
                break
    except (RuntimeError, SystemExit) as error:     # pydrake's assertions are SystemExit
        stopped = context.get_time()
        text = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        failure = (f"Drake stopped the run in the {phase.label} phase at t = {stopped:.3f} s: "
                   f"{text}")
        t = stopped
    wall = time.perf_counter() - start
    lift = float(T_WO[2, 3] - T_WO_start[2, 3]) if lift_at_hold is None else lift_at_hold
    hold_test = test.summary() if test is not None and test.start is not None else None
    held, reason, why = judge(phase=phase, completed=not failure, ever_found=ever_found,
                              lift=lift, slip=None if hold_start is None else slip,
                              fallen=fallen, tilt=tilt, timed_out=timed_out,
                              lift_height=scenario.sequencer.lift_height,
                              hold_test=hold_test)
    logs = {name: np.vstack([logger.FindLog(context).sample_times(),
                             logger.FindLog(context).data()]).T
            for name, logger in loop.loggers.items()}
    logs["pose_error"] = np.array(errors_over_time).reshape(-1, 3)
    logs["object_position"] = np.array(poses_over_time).reshape(-1, 7)   # t, true, estimate
    logs["contact_force"] = np.array(forces_over_time).reshape(-1, 3)
    forces = logs["contact_force"]
    before = forces[:, 0] < (np.inf if grasp_time is None else grasp_time)
    touched = before & (forces[:, 2] > CONTACT_FORCE)
    if loop.visualizer is not None and meshcat is not None:
        loop.visualizer.StopRecording()
        loop.visualizer.PublishRecording()
        if record:
            Path(record).parent.mkdir(parents=True, exist_ok=True)
            Path(record).write_text(meshcat.StaticHtml())
    contacts = loop.contacts.contacts(loop.contacts.GetMyContextFromRoot(context))
    style = int(lookup.style_output.Eval(lookup_context)[0]) if ever_found else None
    notes = {}
    if style is None:
        notes["style"] = "the estimator never trusted a pose, so no target was chosen"
    if pose_error is None:
        notes["pose_error_mm"] = ("the close phase was never reached" if phase < Phase.CLOSE
                                  else "no estimate was trusted before the close")
    if hold_start is None:
        notes["slip_m"] = "the hold phase was never reached"
    if test is not None and hold_test is None:
        notes["hold_test"] = "the hold test was never reached"
    obj = {"name": loop.obj.name, "dimensions": loop.obj.dimensions,
           "symmetry": symmetry.kind}
    return GraspResult(
        held, reason, why, not failure, failure, style,
        None if pose_error is None else float(pose_error[0]),
        None if pose_error is None else float(pose_error[1]), lift,
        None if hold_start is None else float(slip), notes,
        float(_object_contact_forces(loop, context)[0]), float(t), float(wall),
        float(t / wall) if wall > 0 else 0.0, phase.label, scenario, obj, logs,
        hold_test, grasp_time, float(forces[:, 2].max()) if len(forces) else 0.0,
        float(forces[before, 2].max()) if np.any(before) else 0.0,
        float(forces[touched, 0].min()) if np.any(touched) else None, contacts,
        _servo_summary(logs["servo"]))


def _servo_summary(log: np.ndarray) -> dict[str, Any] | None:
    """The servo's solves from its log (time, solve time, success, slack per tick):
    their count, the solve time's median, p95 and maximum (ms), the failed solves and
    the largest slack (mm); None without a solve."""
    solved = log[np.isfinite(log[:, 1])] if len(log) else log
    if not len(solved):
        return None
    times = 1e3 * solved[:, 1]
    return {"solves": int(len(solved)), "median_ms": float(np.median(times)),
            "p95_ms": float(np.percentile(times, 95)), "max_ms": float(times.max()),
            "failed": int(np.sum(solved[:, 2] < 0.5)),
            "largest_slack_mm": float(1e3 * solved[:, 3].max())}


def _centre(T_WO: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Where the object's symmetry ``centre`` (in O) is in W, for its pose ``T_WO``: the
    point that every pose equivalent under its symmetry shares."""
    return T_WO[:3, :3] @ centre + T_WO[:3, 3]


def _move_object(loop: ClosedLoop, plant_context: Context, offset: list[float]) -> None:
    """Move the object by (dx, dy, dyaw) on the table (a disturbance, fig. 17)."""
    plant, body = loop.parts.plant, loop.parts.object_body
    X_WO = plant.EvalBodyPoseInWorld(plant_context, body)
    dx, dy, dyaw = offset
    moved = RigidTransform(RotationMatrix.MakeZRotation(dyaw) @ X_WO.rotation(),
                           X_WO.translation() + [dx, dy, 0.0])
    plant.SetFreeBodyPose(plant_context, body, moved)


__all__ = ["run_grasp"]
