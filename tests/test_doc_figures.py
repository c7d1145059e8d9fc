"""Every benchmark figure the docs quote (tests/doc_figures.py) is what its results file
renders to: a stale figure fails the test (issue 19)."""

import copy
import json
import re
from collections import Counter
from pathlib import Path

from .doc_figures import FIGURES, Cell, describe, lookup, render, value

ROOT = Path(__file__).parents[1]
RESULTS = ROOT / "benchmarks" / "results"
MIN_FIGURES = 8         # per results file covered
MUTATED = {             # one number per results file, which some figure quotes
    "cga.json": "results.drake_grasp.geometric_product_us",
    "hand.json": "results.cga_fingertips_one_us",
    "grasp_planning.json": "objects[object=cylinder].median_seconds",
    "pose.json": "results.all.label.rotation_deg.median",
    "pose_seed1.json": "results.all.label.found_max_rotation_deg",
    "generality.json": "loop.summary.all.real_time_factor",
    "generality_issue16.json": "families.box.median_seconds",
    "grasp_bottle.json":
        "summary.objects_against[estimator.segmentation].bottle.label.pose_error_mm",
    "memory.json": "growth_mib",
    "grasp_label.json": "summary.objects.box.pose_error_mm",
    "grasp_styles.json": "summary.objects.bottle.pose_error_mm",
    "grasp_style2.json": "summary.objects.cylinder.pose_error_mm",
    "grasp_palm_first.json": "summary.all.real_time_factor",
    "grasp.json": "summary.variables[estimator.segmentation].label.pose_error_mm",
    "grasp/trials.jsonl": "[name=bottle, seed 3, estimator.segmentation=label].yaw",
    "sweep.json": "dask_overhead_per_trial_s",
    "places/summary.json": "all.pose_error_mm",
    "places/trials.jsonl": "[name=bottle, seed 3].yaw",
    "robust.json": "groups.finger_law.paper.peak_hand_force_n.median",
    "robust/robust/trials.jsonl": "[90].first_touch_s",   # the bottle at seed 230
    "servo.json": "groups.servo_standard.horizon.real_time_factor_median",
    "loop_profile.json": "runs.label.real_time_factor",
    "loop_profile_before.json": "runs.color.real_time_factor",
    "hand_rate/trials.jsonl": "[16].pose_error_mm",     # the largest, at 5 Hz
    "hand_rate_speed/trials.jsonl": "[0].real_time_factor",
    "segmentation_bias.json": "results.grown 1 px.track.all_mm_median",
    "segmentation_bias_models.json": "results.offset.grown 1 px.track.within_target",
    "segmentation_bias_models_seed1.json": "results.offset.grown 1 px.track.within_target",
    "pose_bias_none.json": "results.all.label-track.rotation_deg.max",
    "pose_bias_none_seed1.json": "results.all.label-track.rotation_deg.max",
    "pose_bias_offset.json": "results.all.label-track.rotation_deg.max",
    "pose_bias_offset_seed1.json": "results.all.label-track.rotation_deg.max",
    "pose_lines.json": "results.all.label-track.rotation_deg.max",
    "pose_lines_seed1.json": "results.all.noise-track.translation_mm.max",
    "tracker/summary.json": "variables[estimator.tracker].lines.real_time_factor",
    "tracker/trials.jsonl": "[0].real_time_factor",
    "search_hidden/trials.jsonl": "[0].real_time_factor",
    "mask_bias/trials.jsonl": "[0].real_time_factor",
    "loop_profile_lines.json": "runs.label.real_time_factor",
    "contact_model/trials.jsonl": "[0].real_time_factor",     # the cylinder, point contact
    "mask_bias_robust/trials.jsonl": "[0].real_time_factor",  # the cylinder, none
    "loop_profile_frames_before.json": "runs.label.real_time_factor",
    "loop_profile_frames.json": "runs.label.real_time_factor",
    "loop_profile_frames_again.json": "runs.color.real_time_factor",
    "pose_compiled_before.json": "results.all.label-track.optimisation_ms.median",
    "pose_compiled.json": "results.all.label-track.optimisation_ms.median",
    "pose_compiled_before_seed1.json": "results.all.label.optimisation_ms.p95",
    "pose_compiled_seed1.json": "results.all.label-track.translation_mm.max",
    "pose_compiled_alone_before.json": "results.all.label.optimisation_ms.median",
    "pose_compiled_alone.json": "results.all.noise-track.optimisation_ms.p95",
    "kernels.json": "rows[0].ours_us",
    "loop_profile_compiled_before.json": "runs.label.real_time_factor",
    "loop_profile_compiled.json": "runs.color.real_time_factor",
    "compiled/before/trials.jsonl": "[0].real_time_factor",   # the cylinder, label
    "compiled/after/trials.jsonl": "[0].real_time_factor",
    "pose_fused_before.json": "results.all.label.optimisation_ms.median",
    "pose_fused.json": "results.all.label-track.optimisation_ms.p95",
    "pose_fused_before_seed1.json": "results.all.label-outline.optimisation_ms.median",
    "pose_fused_seed1.json": "results.all.color-noise.optimisation_ms.p95",
    "loop_profile_fused_before.json": "runs.color.real_time_factor",
    "loop_profile_fused.json": "runs.label.real_time_factor",
    "fused/before/trials.jsonl": "[0].real_time_factor",   # the cylinder, label
    "fused/after/trials.jsonl": "[0].real_time_factor",
    "pose_fused_alone.json": "results.all.label.optimisation_ms.p95",
    "kernels_fused.json": "rows[6].ours_us",
    "kernels_steps.json": "rows[11].ours_us",
    "pose_steps_before.json": "results.all.label.optimisation_ms.median",
    "pose_steps.json": "results.bottle.label.optimisation_ms.p95",
    "pose_steps_before_seed1.json": "results.disk.label.translation_mm.median",
    "pose_steps_seed1.json": "results.all.noise-track.optimisation_ms.p95",
    "pose_steps_before_alone.json": "results.all.color-noise.optimisation_ms.median",
    "pose_steps_alone.json": "results.all.label-track.optimisation_ms.p95",
    "pose_steps_alone_fast.json": "results.all.label.optimisation_ms.median",
    "pose_steps_before_alone_again.json": "results.all.noise-track.optimisation_ms.median",
    "pose_steps_alone_again.json": "results.all.color-noise.optimisation_ms.p95",
    "loop_profile_steps_before.json": "runs.label.real_time_factor",
    "loop_profile_steps.json": "runs.color.real_time_factor",
    "steps/before/trials.jsonl": "[0].real_time_factor",   # the cylinder, label
    "steps/after/trials.jsonl": "[0].real_time_factor",
}


def read(path):
    """A results file's JSON; a .jsonl file's records (one JSON value a line) as a list."""
    text = path.read_text()
    if path.suffix == ".jsonl":
        return [json.loads(line) for line in text.splitlines() if line.strip()]
    return json.loads(text)


def load():
    """The docs' texts by name and the results files' JSON by name."""
    docs = {doc: (ROOT / doc).read_text() for doc in {f.doc for f in FIGURES}}
    results = {source: read(RESULTS / source) for source in {f.source for f in FIGURES}}
    return docs, results


def cells(line):
    """A markdown table line's cells: [0] is before the first "|", [1] the label."""
    return [c.strip() for c in re.split(r"(?<!\\)\|", line)]


def find(lines, anchor):
    """(line number, line) of an anchor; a LookupError unless exactly one line has it."""
    if isinstance(anchor, str):
        found = [(n, line) for n, line in enumerate(lines, 1) if anchor in line]
        if len(found) != 1:
            raise LookupError(f'anchor "{anchor}" is on {len(found)} lines, not 1')
        return found[0]
    header, _ = find(lines, anchor.table)
    found = []
    for n in range(header + 1, len(lines) + 1):
        if not lines[n - 1].startswith("|"):
            break
        if cells(lines[n - 1])[1].startswith(anchor.label):
            found.append((n, lines[n - 1]))
    if len(found) != 1:
        raise LookupError(f'table "{anchor.table}" has {len(found)} rows "{anchor.label}", not 1')
    return found[0]


def cell(line, quote):
    """The text of a Cell of a table line."""
    row = cells(line)
    if quote.col >= len(row) - 1:
        raise LookupError(f"no column {quote.col}")
    text = row[quote.col]
    if quote.part is None:
        return text
    parts = text.split(" / ")
    if quote.part >= len(parts):
        raise LookupError(f'column {quote.col} "{text}" has no part {quote.part}')
    return parts[quote.part].strip()


def agrees(cell_text, rendered):
    """A cell agrees with a rendering that it is, or that it starts with and then goes on
    with words of its own (not with more of a number)."""
    rest = cell_text.removeprefix(rendered)
    return cell_text.startswith(rendered) and (not rest or rest[0] not in "0123456789.,")


def mismatches(docs_text, results, figures=FIGURES):
    """One line per figure the docs quote that its results file does not render to."""
    lines = {doc: text.splitlines() for doc, text in docs_text.items()}
    found = []
    for figure in figures:
        source = f"{figure.source} {describe(figure.key)}"
        try:
            n, line = find(lines[figure.doc], figure.anchor)
        except LookupError as error:
            found.append(f"{figure.doc}: {error} (for {source})")
            continue
        where = f"{figure.doc}:{n}"
        try:
            rendered = render(figure, value(figure, results[figure.source]))
        except Exception as error:      # a key or a file that changed: report, go on
            found.append(f"{where}: {source} does not render: {error!r}")
            continue
        if isinstance(figure.quote, Cell):
            try:
                quoted = cell(line, figure.quote)
            except LookupError as error:
                found.append(f"{where}: {error} (for {source})")
                continue
            ok = agrees(quoted, rendered)
        else:
            quoted = figure.quote
            if quoted not in line:
                found.append(f'{where} does not quote "{quoted}"; {source} renders "{rendered}"')
                continue
            ok = quoted == rendered
        if not ok:
            found.append(f'{where} quotes "{quoted}"; {source} renders "{rendered}"')
    return found


def test_every_quoted_figure_is_what_its_results_file_renders():
    docs, results = load()
    found = mismatches(docs, results)
    assert not found, "stale figures in the docs:\n" + "\n".join(found)


def test_the_check_covers_every_results_file_and_sees_a_changed_value():
    docs, results = load()
    per_file = Counter(f.source for f in FIGURES)
    assert set(per_file) == set(MUTATED), per_file
    assert all(count >= MIN_FIGURES for count in per_file.values()), per_file
    before = set(mismatches(docs, results))
    for source, path in MUTATED.items():
        changed = copy.deepcopy(results)
        parent, _, last = path.rpartition(".")
        lookup(changed[source], parent)[last] *= 1.1
        new = set(mismatches(docs, changed)) - before
        assert any(f"{source} {path} renders" in line for line in new), (source, path, new)
