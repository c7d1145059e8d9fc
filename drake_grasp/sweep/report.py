"""A sweep's summary: held rates per object and style with Wilson 95% intervals, the
reasons of the rest, median pose errors and real-time factors, the held rate against
each swept variable; as ``summary.json``, ``summary.md`` and plots.

A rate counts every trial; ``ran`` and ``held_of_ran`` count only the trials that ran
(not refused, not failed in error), so a cluster's crash shows apart from the grasps."""

import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import numpy as np

from .definition import Sweep, object_labels

#: z of the two-sided 95% interval.
Z95 = 1.959963984540054


def wilson(held: int, trials: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval (low, high) of a rate of ``held`` in ``trials``; (0, 1)
    with no trials.

    Examples
    --------
    >>> [round(x, 3) for x in wilson(9, 10)]
    [0.596, 0.982]
    """
    if trials == 0:
        return 0.0, 1.0
    p = held / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / (
        1 + z * z / trials)
    return max(0.0, centre - half), min(1.0, centre + half)


def _median(values: list[Any]) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.median(values)) if values else None


def _group(records: list[dict[str, Any]]) -> dict[str, Any]:
    held = sum(r["outcome"] == "held" for r in records)
    low, high = wilson(held, len(records))
    ran = [r for r in records if r["outcome"] in ("held", "not held")]
    return {"trials": len(records), "held": held, "rate": held / len(records) if records else None,
            "interval_95": [low, high], "ran": len(ran),
            "held_of_ran": held / len(ran) if ran else None,
            "pose_error_mm": _median([r.get("pose_error_mm") for r in ran]),
            "pose_error_deg": _median([r.get("pose_error_deg") for r in ran]),
            "real_time_factor": _median([r.get("real_time_factor") for r in ran]),
            "wall_time_s": _median([r.get("wall_time_s") for r in records])}


def _value(record: dict[str, Any], path: str) -> Any:
    if path == "object":
        return record.get("object")
    return record["config"]["overrides"].get(path)


def _order(value: str) -> tuple[int, float, str]:
    """Groups in order: by number where they are numbers, else by name."""
    try:
        return 0, float(value.split("–")[0]), value
    except ValueError:
        return 1, 0.0, value


def summarize(records: list[dict[str, Any]], sweep: Sweep) -> dict[str, Any]:
    """The summary of a sweep's records (as JSON data), its groups in the sweep's order of
    objects and in the order of the values of each variable."""
    labels = object_labels(sweep.objects or [None])
    by_object: dict[str, list] = {label: [] for label in labels}
    by_style: dict[tuple[str, int], list] = defaultdict(list)
    reasons: dict[str, int] = defaultdict(int)
    record_names = []
    for record in records:
        name = record.get("object") or record["config"].get("label") or labels[0]
        record_names.append(name)
        by_object.setdefault(name, []).append(record)
        by_style[name, record.get("style") or 0].append(record)
        if record["outcome"] != "held":
            reasons[record.get("reason") or record["outcome"]] += 1
    names = list(by_object)
    styles = {f"{name}, style {style or '-'}": by_style[name, style]
              for name, style in sorted(by_style, key=lambda k: (names.index(k[0]), k[1]))}
    variables, by_object_and = {}, {}
    for path in sweep.swept():
        values = [_value(r, path) for r in records]
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        if values and numeric and len(set(values)) > 6:       # draws: five quantile bins
            edges = np.quantile(values, np.linspace(0, 1, 6))
            bins = np.clip(np.searchsorted(edges, values, side="right") - 1, 0, 4)
            keys = [f"{edges[k]:.3g}–{edges[k + 1]:.3g}" for k in bins]
        else:
            keys = [str(value) for value in values]
        groups: dict[str, list] = defaultdict(list)
        pairs: dict[tuple[str, str], list] = defaultdict(list)
        for record, name, key in zip(records, record_names, keys):
            groups[key].append(record)
            pairs[name, key].append(record)
        order = labels if path == "object" else sorted(groups, key=_order)
        variables[path] = {value: _group(groups[value]) for value in order if value in groups}
        if path != "object":              # each object's trials against the variable
            by_object_and[path] = {name: {value: _group(pairs[name, value]) for value in order
                                          if pairs.get((name, value))} for name in names}
    return {"trials": len(records), "all": _group(records),
            "outcomes": {o: sum(r["outcome"] == o for r in records)
                         for o in ("held", "not held", "refused", "error")},
            "reasons": dict(sorted(reasons.items(), key=lambda item: -item[1])),
            "objects": {k: _group(v) for k, v in by_object.items() if v},
            "styles": {k: _group(v) for k, v in styles.items()},
            "variables": variables, "objects_against": by_object_and}


def _row(name: str, group: dict[str, Any]) -> str:
    low, high = group["interval_95"]

    def show(value: float | None, fmt: str) -> str:
        return "–" if value is None else format(value, fmt)

    error = ("–" if group["pose_error_mm"] is None else
             f"{group['pose_error_mm']:.2f} mm / {group['pose_error_deg']:.2f}°")
    of_ran = "–" if group["held_of_ran"] is None else f"{100 * group['held_of_ran']:.0f}%"
    return (f"| {name} | {group['held']}/{group['trials']} | {100 * (group['rate'] or 0):.0f}% "
            f"[{100 * low:.0f}, {100 * high:.0f}] | {of_ran} of {group['ran']} | {error} | "
            f"{show(group['real_time_factor'], '.2f')} |")


def markdown(summary: dict[str, Any], title: str) -> str:
    """The summary as a markdown page."""
    head = ("| | held | rate [Wilson 95%] | held of those that ran | median pose error at the "
            "grasp | median real-time factor |\n|---|---|---|---|---|---|")
    lines = [f"# {title}", "", f"{summary['trials']} trials: " + ", ".join(
        f"{count} {outcome}" for outcome, count in summary["outcomes"].items() if count), "",
        "## Per object", "", head]
    lines += [_row(name, group) for name, group in summary["objects"].items()]
    lines += [_row("all", summary["all"]), "", "## Per object and style", "", head]
    lines += [_row(name, group) for name, group in summary["styles"].items()]
    if summary["reasons"]:
        lines += ["", "## Why the rest were not held", "", "| reason | trials |", "|---|---|"]
        lines += [f"| {reason} | {count} |" for reason, count in summary["reasons"].items()]
    for path, groups in summary["variables"].items():
        if path == "object":              # the table per object above
            continue
        lines += ["", f"## Against {path}", "", head.replace("| |", f"| {path} |", 1)]
        lines += [_row(value, group) for value, group in groups.items()]
        lines += ["", f"## Per object against {path}", "", head]
        lines += [_row(f"{name}, {value}", group)
                  for name, by_value in summary["objects_against"][path].items()
                  for value, group in by_value.items()]
    return "\n".join(lines) + "\n"


def plot(summary: dict[str, Any], records: list[dict[str, Any]], folder: Path) -> list[Path]:
    """PNGs: the held rate (with its interval) against each swept variable, and the
    distribution of the pose errors at the grasp. Returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    for path, groups in summary["variables"].items():
        figure, axes = plt.subplots(figsize=(max(4.0, 0.8 * len(groups) + 2), 3.2))
        names = list(groups)
        rates = [100 * (groups[n]["rate"] or 0) for n in names]
        # The interval holds its rate, but for rounding (a rate of 1 over 1 - 1e-17).
        low = [max(0.0, r - 100 * groups[n]["interval_95"][0]) for r, n in zip(rates, names)]
        high = [max(0.0, 100 * groups[n]["interval_95"][1] - r) for r, n in zip(rates, names)]
        axes.bar(range(len(names)), rates, yerr=[low, high], capsize=4, color="tab:blue")
        axes.set_xticks(range(len(names)), names, rotation=30, ha="right", fontsize=8)
        axes.set_ylim(0, 105)
        axes.set_ylabel("held (%), Wilson 95%")
        axes.set_xlabel(path)
        axes.set_title(f"Held rate against {path}", fontsize=10)
        figure.tight_layout()
        paths.append(folder / f"held_by_{path.replace('.', '_')}.png")
        figure.savefig(paths[-1], dpi=110)
        plt.close(figure)
    errors = [(r["pose_error_mm"], r["pose_error_deg"]) for r in records
              if r.get("pose_error_mm") is not None]
    if errors:
        figure, (left, right) = plt.subplots(1, 2, figsize=(8, 3.2))
        millimetres, degrees = zip(*errors)
        left.hist(millimetres, bins=30, color="tab:green")
        left.set_xlabel("position error at the grasp (mm)")
        left.set_ylabel("trials")
        right.hist(degrees, bins=30, color="tab:red")
        right.set_xlabel("orientation error at the grasp (deg)")
        figure.suptitle(f"Pose estimate at the grasp, {len(errors)} trials", fontsize=10)
        figure.tight_layout()
        paths.append(folder / "pose_error.png")
        figure.savefig(paths[-1], dpi=110)
        plt.close(figure)
    return paths


def write_summary(folder: str | Path, records: list[dict[str, Any]], sweep: Sweep,
                  title: str = "Sweep") -> dict[str, Any]:
    """Write ``summary.json``, ``summary.md`` and the plots into ``folder``; returns the
    summary, with ``plots``: the plots' file names in ``folder``."""
    folder = Path(folder)
    summary = summarize(records, sweep)
    (folder / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")
    (folder / "summary.md").write_text(markdown(summary, title))
    summary["plots"] = [p.name for p in plot(summary, records, folder)]
    return summary


__all__ = ["wilson", "summarize", "markdown", "plot", "write_summary", "Z95"]
