"""Run one closed-loop grasp (sec. 9) and judge it: ``run_grasp(scenario)`` → GraspResult.

The object counts as held when the hold phase has completed, the object's origin stands
at least ``HELD_LIFT`` above where it stood, and its centre (of its bounding box) moved
less than ``HELD_SLIP`` relative to the palm at every sample (0.1 s) of the hold.
"""

import json
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.analysis import Simulator

from .diagram import build_grasp_diagram, set_initial_state
from .systems.grasp_sequencer import PHASES

HELD_LIFT = 0.08
HELD_SLIP = 0.01


@dataclass
class GraspResult:
    """The outcome of one grasp; ``to_json`` writes the fields below and the logs.

    ``logs`` holds time series as arrays with time first: ``error`` (ε), ``q_actual``,
    ``q_blend`` (α_d), ``q_target``, ``phase``, ``found`` (every 10 ms); ``pose_error``
    (mm, deg), ``object_position`` (true xyz, then estimated xyz), ``contact_force``
    (N on the object) every 0.1 s. ``contact_force_n`` is the force at the end."""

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
    logs: dict = field(default_factory=dict, repr=False)

    def to_json(self, path):
        data = {k: v for k, v in asdict(self).items() if k != "logs"}
        data["logs"] = {k: np.asarray(v).tolist() for k, v in self.logs.items()}
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        Path(path).write_text(json.dumps(data, indent=1) + "\n")


def _object_contact_force(grasp, context):
    """Sum of the contact force magnitudes (N) on the object now."""
    plant = grasp.plant
    results = plant.get_contact_results_output_port().Eval(plant.GetMyContextFromRoot(context))
    inspector = grasp.scene_graph.model_inspector()
    body = grasp.object_body
    total = 0.0
    for i in range(results.num_hydroelastic_contacts()):
        info = results.hydroelastic_contact_info(i)
        surface = info.contact_surface()
        bodies = {plant.GetBodyFromFrameId(inspector.GetFrameId(g)).index()
                  for g in (surface.id_M(), surface.id_N())}
        if body.index() in bodies:
            total += np.linalg.norm(info.F_Ac_W().translational())
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        if body.index() in (info.bodyA_index(), info.bodyB_index()):
            total += np.linalg.norm(info.contact_force())
    return total


def run_grasp(scenario, meshcat=None, record=None, progress=print, step=0.1):
    """Simulate ``scenario`` until the sequencer is done (or its ``duration``).

    Parameters
    ----------
    scenario : Scenario
    meshcat : Meshcat, optional
        Draw it there (needed for ``record``; started if not given).
    record : path, optional
        Write a self-contained Meshcat HTML recording of the whole run here.
    progress : callable or None
        Gets a one-line report about once a simulated second.

    Returns
    -------
    GraspResult
    """
    if record and meshcat is None:
        from pydrake.geometry import StartMeshcat

        meshcat = StartMeshcat()
    grasp = build_grasp_diagram(scenario, meshcat)
    context = grasp.diagram.CreateDefaultContext()
    set_initial_state(grasp, context, scenario)
    simulator = Simulator(grasp.diagram, context)
    plant_context = grasp.plant.GetMyContextFromRoot(context)
    sequencer_context = grasp.sequencer.GetMyContextFromRoot(context)
    estimator_context = grasp.estimator.GetMyContextFromRoot(context)
    lookup_context = grasp.lookup.GetMyContextFromRoot(context)
    if grasp.visualizer is not None and record:
        grasp.visualizer.StartRecording()
    start = time.perf_counter()
    simulator.Initialize()
    z_start = grasp.plant.EvalBodyPoseInWorld(plant_context, grasp.object_body).translation()[2]
    disturbances = sorted(scenario.disturbances, key=lambda d: d.time)
    pose_error = (np.nan, np.nan)
    hold_start = None
    errors_over_time, poses_over_time, forces_over_time = [], [], []
    t, next_report = 0.0, 0.0
    while t < scenario.duration - 1e-9:
        t = min(t + step, scenario.duration)
        while disturbances and disturbances[0].time <= t:
            _move_object(grasp, plant_context, disturbances.pop(0).offset)
        simulator.AdvanceTo(t)
        phase = grasp.sequencer.phase(sequencer_context)
        X_WO = grasp.plant.EvalBodyPoseInWorld(plant_context, grasp.object_body).GetAsMatrix4()
        X_WP = grasp.plant.EvalBodyPoseInWorld(plant_context, grasp.palm).GetAsMatrix4()
        estimate = grasp.estimator.GetOutputPort("estimate").Eval(estimator_context)
        if estimate is not None and estimate.found:
            angle, distance = grasp.obj.symmetry.pose_error(estimate.X_WO, X_WO)
            errors_over_time.append((t, 1e3 * distance, np.degrees(angle)))
        poses_over_time.append(np.r_[t, X_WO[:3, 3], np.full(3, np.nan) if estimate is None
                                     or not estimate.found else estimate.X_WO[:3, 3]])
        forces_over_time.append((t, _object_contact_force(grasp, context)))
        if phase == "close" and np.isnan(pose_error[0]) and errors_over_time:
            pose_error = errors_over_time[-1][1:]    # the last estimate found before it
        if phase in ("hold", "done"):      # the object's centre in the palm frame
            in_palm = np.linalg.solve(X_WP, X_WO)
            centre = in_palm[:3, :3] @ grasp.model_center + in_palm[:3, 3]
            if hold_start is None:
                hold_start, slip = centre, 0.0
            slip = max(slip, float(np.linalg.norm(centre - hold_start)))
        if progress is not None and t >= next_report - 1e-9:
            epsilon = grasp.lookup.GetOutputPort("error").Eval(lookup_context)[0]
            progress(f"  t = {t:4.1f} s  {phase:<8} ε = {epsilon:5.2f}  object z = "
                     f"{X_WO[2, 3]:6.3f} m  estimate "
                     f"{'found' if estimate is not None and estimate.found else 'not found'}")
            next_report += 1.0
        if phase == "done":
            break
    wall = time.perf_counter() - start
    lift = X_WO[2, 3] - z_start
    if hold_start is None:
        slip = np.inf
    held = bool(phase == "done" and lift >= HELD_LIFT and slip < HELD_SLIP)
    logs = {name: np.vstack([logger.FindLog(context).sample_times(),
                             logger.FindLog(context).data()]).T
            for name, logger in grasp.loggers.items()}
    logs["pose_error"] = np.array(errors_over_time).reshape(-1, 3)
    logs["object_position"] = np.array(poses_over_time).reshape(-1, 7)   # t, true, estimate
    logs["contact_force"] = np.array(forces_over_time).reshape(-1, 2)
    if grasp.visualizer is not None and record:
        grasp.visualizer.StopRecording()
        grasp.visualizer.PublishRecording()
        Path(record).parent.mkdir(parents=True, exist_ok=True)
        Path(record).write_text(meshcat.StaticHtml())
    style = int(grasp.lookup.GetOutputPort("style").Eval(lookup_context)[0])
    return GraspResult(held, style, float(pose_error[0]), float(pose_error[1]), float(lift),
                       float(slip), float(_object_contact_force(grasp, context)), float(t),
                       float(wall), float(t / wall), phase, logs)


def save_plots(result, folder):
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
    axes.plot(logs["error"][:, 0], logs["error"][:, 1], label="ε")
    axes.plot(logs["error"][:, 0], np.exp(-logs["error"][:, 1] ** 2), label="e^(−ε²)")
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


def _move_object(grasp, plant_context, offset):
    """Move the object by (dx, dy, dyaw) on the table (a disturbance, fig. 17)."""
    X = grasp.plant.EvalBodyPoseInWorld(plant_context, grasp.object_body)
    dx, dy, dyaw = offset
    moved = RigidTransform(RotationMatrix.MakeZRotation(dyaw) @ X.rotation(),
                           X.translation() + [dx, dy, 0.0])
    grasp.plant.SetFreeBodyPose(plant_context, grasp.object_body, moved)


__all__ = ["run_grasp", "save_plots", "GraspResult", "HELD_LIFT", "HELD_SLIP", "PHASES"]
