"""Plots of one grasp that read without the code: the hand pose error ε of eq. 59 and its
blend weight, the finger angles (measured, α_d of eq. 59, α_t), and the pose estimate's
error, each over time with the grasp's phases shaded, one quantity per axis."""

from pathlib import Path
from typing import Any

import numpy as np

from .policy import Phase
from .result import GraspResult

#: Background colours of the phases (light, so the curves stay readable).
PHASE_COLORS = {Phase.WAIT: "#f2f2f2", Phase.APPROACH: "#e8f0fa", Phase.REACH: "#e6f5ea",
                Phase.CLOSE: "#fbeee0", Phase.LIFT: "#f3e8f7", Phase.HOLD: "#fdf6d8",
                Phase.TEST: "#fde7e7", Phase.DONE: "#ffffff"}


def phase_spans(phase_log: np.ndarray) -> list[tuple[Phase, float, float]]:
    """The (phase, start, end) spans (s) of a phase log (n, 2) of (time, phase value)."""
    if not len(phase_log):
        return []
    times, values = phase_log[:, 0], phase_log[:, 1].astype(int)
    edges = np.flatnonzero(np.diff(values)) + 1
    starts = np.concatenate([[0], edges])
    ends = np.concatenate([edges, [len(values) - 1]])
    return [(Phase(int(values[a])), float(times[a]), float(times[b]))
            for a, b in zip(starts, ends)]


def _shade(axes: Any, spans: list[tuple[Phase, float, float]], label: bool) -> None:
    """The phases as background bands, named along the top if ``label``."""
    for phase, start, end in spans:
        axes.axvspan(start, end, color=PHASE_COLORS[phase], zorder=0, lw=0)
        if label and end - start > 0.25:
            axes.text(0.5 * (start + end), 0.97, phase.label,
                      transform=axes.get_xaxis_transform(), ha="center", va="top",
                      fontsize=7, color="0.35")


#: The files :func:`save_plots` writes.
PLOT_NAMES = ("epsilon.png", "joints.png", "pose_error.png")


def _with_gaps(log: np.ndarray, step: float = 0.1) -> np.ndarray:
    """``log`` (time first) with a row of NaN wherever more than ``step`` passed between
    two samples, so that a line is broken where the values are missing."""
    if len(log) < 2:
        return log
    breaks = np.flatnonzero(np.diff(log[:, 0]) > 1.5 * step) + 1
    gap = np.full((1, log.shape[1]), np.nan)
    return np.insert(log, breaks, gap, axis=0) if len(breaks) else log


def save_plots(result: GraspResult, folder: str | Path, title: str = "") -> list[Path]:
    """Write ``epsilon.png``, ``joints.png`` and ``pose_error.png`` of ``result`` into
    ``folder`` (made if missing); ``title`` (e.g. the scenario and the object) heads each.
    Returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    logs = result.logs
    spans = phase_spans(logs["phase"])
    outcome = "held" if result.held else f"not held: {result.reason}"
    if result.failure:
        outcome += f", stopped at t = {result.sim_time_s:.2f} s"
    heading = f"{title} ({outcome})" if title else outcome
    paths = []

    def save(figure: Any, name: str, what: str) -> None:
        figure.suptitle(f"{what}\n{heading}", fontsize=10)
        figure.tight_layout()
        paths.append(folder / name)
        figure.savefig(paths[-1], dpi=110)
        plt.close(figure)

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 4.6), sharex=True)
    t, epsilon = logs["epsilon"][:, 0], logs["epsilon"][:, 1]
    top.plot(t, epsilon, color="tab:blue")
    top.set_ylabel("hand pose error ε (eq. 59)")
    bottom.plot(t, np.exp(-epsilon ** 2), color="tab:orange")
    bottom.set_ylabel("blend weight e^(−ε²)")
    bottom.set_ylim(-0.05, 1.05)
    bottom.set_xlabel("time (s)")
    for k, axes in enumerate((top, bottom)):
        _shade(axes, spans, label=k == 0)
    save(figure, "epsilon.png", "Hand pose error ε of eq. 59 and the weight it gives the "
                                "target angles")

    figure, grid = plt.subplots(2, 2, figsize=(9, 5.4), sharex=True)
    names = ("spread", "inner joint, finger 1", "inner joint, finger 2",
             "inner joint, finger 3")
    for k, (axes, name) in enumerate(zip(grid.ravel(), names)):
        for key, style, label in (("q_actual", "-", "measured"),
                                  ("q_blend", "--", "α_d (eq. 59)"),
                                  ("q_target", ":", "α_t (the target)")):
            axes.plot(logs[key][:, 0], np.degrees(logs[key][:, 1 + k]), style, label=label)
        axes.set_title(name, fontsize=9)
        axes.set_ylabel("angle (deg)")
        _shade(axes, spans, label=k < 2)
    grid[0, 0].legend(fontsize=8, loc="lower right")
    for axes in grid[1]:
        axes.set_xlabel("time (s)")
    save(figure, "joints.png", "Finger angles: measured, commanded by eq. 59, and the target's")

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 4.6), sharex=True)
    error = _with_gaps(logs["pose_error"])
    top.plot(error[:, 0], error[:, 1], ".-", ms=3, color="tab:green")
    top.set_ylabel("position error (mm)")
    bottom.plot(error[:, 0], error[:, 2], ".-", ms=3, color="tab:red")
    bottom.set_ylabel("orientation error (deg)")
    bottom.set_xlabel("time (s)")
    for k, axes in enumerate((top, bottom)):
        _shade(axes, spans, label=k == 0)
        axes.set_xlim(0.0, result.sim_time_s)
    save(figure, "pose_error.png", "Pose estimate against the true pose (up to the object's "
                                   "symmetry), at every 0.1 s the estimate was found")
    return paths


__all__ = ["save_plots", "phase_spans", "PHASE_COLORS", "PLOT_NAMES"]
