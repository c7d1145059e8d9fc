"""Run one closed-loop grasp (sec. 9) and judge it: ``run_grasp(scenario=...)`` →
GraspResult.

The object counts as held when the hold phase has completed, the object's origin stands
at least ``HELD_LIFT`` above where it stood, and its centre (of its bounding box) moved
less than ``HELD_SLIP`` relative to the palm at every sample (0.1 s) of the hold.
"""

import json
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import Context

from .closed_loop import ClosedLoop, build_closed_loop, set_initial_state
from .config import Scenario
from .policy import Phase

HELD_LIFT = 0.08
HELD_SLIP = 0.01


@dataclass
class GraspResult:
    """The outcome of one grasp; ``to_json`` writes the fields below, the resolved
    scenario and the logs.

    ``logs`` holds time series as arrays with time first: ``epsilon`` (ε), ``q_actual``,
    ``q_blend`` (α_d), ``q_target``, ``phase`` (:class:`~drake_grasp.policy.Phase`
    values), ``found`` (every control period); ``pose_error`` (mm, deg),
    ``object_position`` (true xyz, then estimated xyz), ``contact_force`` (N on the
    object) every 0.1 s. ``contact_force_n`` is the force at the end."""

    held: bool
    style: int
    pose_error_mm: float
    pose_error_deg: float
    lift_m: float
    slip_m: float
    contact_force_n: float
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float
    phase: str
    scenario: Scenario | None = field(default=None, repr=False)
    logs: dict = field(default_factory=dict, repr=False)

    def to_json(self, path: str | Path) -> None:
        """Write the result, its scenario and its logs as JSON to ``path``."""
        data = {k: v for k, v in asdict(self).items() if k not in ("logs", "scenario")}
        if self.scenario is not None:
            data["scenario"] = yaml.safe_load(self.scenario.to_yaml())
        data["logs"] = {k: np.asarray(v).tolist() for k, v in self.logs.items()}
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(data, indent=1) + "\n")


def _object_contact_force(loop: ClosedLoop, context: Context) -> float:
    """Sum of the contact force magnitudes (N) on the object now."""
    plant, body = loop.parts.plant, loop.parts.object_body
    results = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(context))
    inspector = loop.parts.scene_graph.model_inspector()
    total = 0.0
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        bodies = {plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index()
                  for g in (surface.id_M(), surface.id_N())}
        if body.index() in bodies:
            total += float(np.linalg.norm(info.F_Ac_W().translational()))
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        if body.index() in (info.bodyA_index(), info.bodyB_index()):
            total += float(np.linalg.norm(info.contact_force()))
    return total


def run_grasp(*, scenario: Scenario, meshcat: Meshcat | None = None,
              record: str | Path | None = None,
              progress: Callable[[str], Any] | None = print, step: float = 0.1) -> GraspResult:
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

    Returns
    -------
    GraspResult
    """
    if record and meshcat is None:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
    loop = build_closed_loop(scenario, meshcat)
    plant, sequencer, lookup = loop.parts.plant, loop.control.sequencer, loop.control.lookup
    estimator = loop.perception.estimator
    context = loop.diagram.CreateDefaultContext()
    set_initial_state(loop, context, scenario)
    simulator = Simulator(loop.diagram, context)
    ApplySimulatorConfig(scenario.simulator, simulator)
    plant_context = plant.GetMyContextFromRoot(context)
    sequencer_context = sequencer.GetMyContextFromRoot(context)
    estimator_context = estimator.GetMyContextFromRoot(context)
    lookup_context = lookup.GetMyContextFromRoot(context)
    if loop.visualizer is not None and record:
        loop.visualizer.StartRecording()
    start = time.perf_counter()
    simulator.Initialize()
    z_start = plant.EvalBodyPoseInWorld(plant_context, loop.parts.object_body).translation()[2]
    disturbances = sorted(scenario.disturbances, key=lambda d: d.time)
    symmetry, centre = loop.obj.symmetry, estimator.estimator.model.center
    pose_error = (np.nan, np.nan)
    hold_start = None
    errors_over_time, poses_over_time, forces_over_time = [], [], []
    t, next_report = 0.0, 0.0
    while t < scenario.duration - 1e-9:
        t = min(t + step, scenario.duration)
        while disturbances and disturbances[0].time <= t:
            _move_object(loop, plant_context, disturbances.pop(0).offset)
        simulator.AdvanceTo(t)
        phase = sequencer.phase(sequencer_context)
        T_WO = plant.EvalBodyPoseInWorld(plant_context, loop.parts.object_body).GetAsMatrix4()
        T_WH = plant.EvalBodyPoseInWorld(plant_context, loop.parts.palm).GetAsMatrix4()
        estimate = estimator.last_estimate(estimator_context)
        found = estimate is not None and estimate.found
        T_WO_estimated = estimate.T_WO if estimate is not None and found else None
        if T_WO_estimated is not None:
            angle, distance = symmetry.difference(T_WO_estimated, T_WO)
            errors_over_time.append((t, 1e3 * distance, np.degrees(angle)))
        poses_over_time.append(np.r_[t, T_WO[:3, 3], np.full(3, np.nan) if T_WO_estimated
                                     is None else T_WO_estimated[:3, 3]])
        forces_over_time.append((t, _object_contact_force(loop, context)))
        if phase == Phase.CLOSE and np.isnan(pose_error[0]) and errors_over_time:
            pose_error = errors_over_time[-1][1:]    # the last estimate found before it
        if phase >= Phase.HOLD:            # the object's centre in the palm frame
            in_palm = np.linalg.solve(T_WH, T_WO)
            centre_in_palm = in_palm[:3, :3] @ centre + in_palm[:3, 3]
            if hold_start is None:
                hold_start, slip = centre_in_palm, 0.0
            slip = max(slip, float(np.linalg.norm(centre_in_palm - hold_start)))
        if progress is not None and t >= next_report - 1e-9:
            epsilon = lookup.epsilon_output.Eval(lookup_context)[0]
            # Once latched, the fingers no longer read ε (the object is in the hand).
            gap = "latched   " if phase >= Phase.CLOSE else f"ε = {epsilon:5.2f}"
            progress(f"  t = {t:4.1f} s  {phase.label:<8} {gap}  object z = "
                     f"{T_WO[2, 3]:6.3f} m  estimate {'found' if found else 'not found'}")
            next_report += 1.0
        if phase == Phase.DONE:
            break
    wall = time.perf_counter() - start
    lift = T_WO[2, 3] - z_start
    if hold_start is None:
        slip = np.inf
    held = bool(phase == Phase.DONE and lift >= HELD_LIFT and slip < HELD_SLIP)
    logs = {name: np.vstack([logger.FindLog(context).sample_times(),
                             logger.FindLog(context).data()]).T
            for name, logger in loop.loggers.items()}
    logs["pose_error"] = np.array(errors_over_time).reshape(-1, 3)
    logs["object_position"] = np.array(poses_over_time).reshape(-1, 7)   # t, true, estimate
    logs["contact_force"] = np.array(forces_over_time).reshape(-1, 2)
    if loop.visualizer is not None and meshcat is not None and record:
        loop.visualizer.StopRecording()
        loop.visualizer.PublishRecording()
        Path(record).parent.mkdir(parents=True, exist_ok=True)
        Path(record).write_text(meshcat.StaticHtml())
    style = int(lookup.style_output.Eval(lookup_context)[0])
    return GraspResult(held, style, float(pose_error[0]), float(pose_error[1]), float(lift),
                       float(slip), float(_object_contact_force(loop, context)), float(t),
                       float(wall), float(t / wall), phase.label, scenario, logs)


def save_plots(result: GraspResult, folder: str | Path) -> list[Path]:
    """PNGs of ε, the joint angles (actual, α_d, α_t) and the pose error over time; returns
    their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    logs = result.logs
    paths = []

    def save(figure, name):
        paths.append(folder / name)
        figure.tight_layout()
        figure.savefig(paths[-1], dpi=110)
        plt.close(figure)

    figure, axes = plt.subplots(figsize=(7, 3))
    axes.plot(logs["epsilon"][:, 0], logs["epsilon"][:, 1], label="ε")
    axes.plot(logs["epsilon"][:, 0], np.exp(-logs["epsilon"][:, 1] ** 2), label="e^(−ε²)")
    axes.set_xlabel("time (s)")
    axes.legend()
    axes.set_title("pose error of the hand to the target (eq. 59)")
    save(figure, "epsilon.png")
    figure, grid = plt.subplots(2, 2, figsize=(9, 5), sharex=True)
    for k, (axes, name) in enumerate(zip(grid.ravel(), ("spread", "inner 1", "inner 2",
                                                          "inner 3"))):
        for key, style in (("q_actual", "-"), ("q_blend", "--"), ("q_target", ":")):
            axes.plot(logs[key][:, 0], np.degrees(logs[key][:, 1 + k]), style,
                      label={"q_actual": "actual", "q_blend": "α_d (eq. 59)",
                             "q_target": "α_t (target)"}[key])
        axes.set_title(name)
        axes.set_ylabel("deg")
    grid[0, 0].legend(fontsize=8)
    for axes in grid[1]:
        axes.set_xlabel("time (s)")
    save(figure, "joints.png")
    figure, axes = plt.subplots(figsize=(7, 3))
    error = logs["pose_error"]
    axes.plot(error[:, 0], error[:, 1], label="position (mm)")
    axes.plot(error[:, 0], error[:, 2], label="orientation (deg)")
    axes.set_xlabel("time (s)")
    axes.legend()
    axes.set_title("pose estimation error (estimate against the true pose)")
    save(figure, "pose_error.png")
    return paths


def _move_object(loop: ClosedLoop, plant_context: Context, offset: list[float]) -> None:
    """Move the object by (dx, dy, dyaw) on the table (a disturbance, fig. 17)."""
    plant, body = loop.parts.plant, loop.parts.object_body
    X_WO = plant.EvalBodyPoseInWorld(plant_context, body)
    dx, dy, dyaw = offset
    moved = RigidTransform(RotationMatrix.MakeZRotation(dyaw) @ X_WO.rotation(),
                           X_WO.translation() + [dx, dy, 0.0])
    plant.SetFreeBodyPose(plant_context, body, moved)


__all__ = ["run_grasp", "save_plots", "GraspResult", "HELD_LIFT", "HELD_SLIP"]
