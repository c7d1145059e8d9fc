"""The benchmark figures README.md and docs/results.md quote, and where each comes from.

A row (`Figure`) says where a figure is quoted and how to render it from
benchmarks/results/:

- doc: "README.md" or "docs/results.md".
- anchor: a substring that must occur on exactly one line of the doc, or a `Row`: the line
  of a markdown table (found by a substring of its header line) whose first cell starts
  with a label. Line numbers are found at run time.
- quote: the quoted text, which must occur on that line, or a `Cell`: a table column
  (the row's label is column 1), optionally one " / " part of it. A cell may go on after
  its figure with words of its own ("6, 0.144 (its ring)", "197 µs¹").
- source: the results file, relative to benchmarks/results/; a .jsonl file (JSON Lines)
  is the list of its records.
- key: a key path into it ("results.all.label.rotation_deg.median", "rss_mib[-1]",
  "objects[object=cup].median_seconds" for the list item whose "object" is "cup",
  "summary.variables[estimator.segmentation].label.held" for a key with a dot in it); a
  tuple of key paths, whose values are rendered together; or a `Derived`: a described
  function of the whole file (for ranges, sums and other figures computed from it).
- render: a format string (a tuple of values fills its fields in turn) or a function of
  the value.

To add a figure, add a row with `add` next to its neighbours in the doc; the test
(tests/test_doc_figures.py) checks every row against the JSON.
"""

import math
import re
import statistics
from collections.abc import Callable
from typing import Any, NamedTuple

README = "README.md"
RESULTS_MD = "docs/results.md"
OBJECTS = ("cylinder", "box", "sphere", "disk", "bottle", "cup")   # the library, as tabled
POSE_OBJECTS = ("cylinder", "bottle", "box", "disk", "cup")        # pose.json's order


class Row(NamedTuple):
    """The line of the table whose header contains `table` and whose first cell starts
    with `label`."""
    table: str
    label: str


class Cell(NamedTuple):
    """Column `col` of a table line (the label is column 1), or its " / " part `part`."""
    col: int
    part: int | None = None


class Derived(NamedTuple):
    """A figure computed from a whole results file: `text` says how, `of` computes it."""
    text: str
    of: Callable[[Any], Any]


class Figure(NamedTuple):
    """One quoted figure (see the module docstring)."""
    doc: str
    anchor: str | Row
    quote: str | Cell
    source: str
    key: str | tuple[str, ...] | Derived
    render: str | Callable[[Any], str]


FIGURES: list[Figure] = []


def add(doc, anchor, source, *figures):
    """Register figures quoted on one doc line from one results file: (quote, key, render)."""
    FIGURES.extend(Figure(doc, anchor, quote, source, key, render)
                   for quote, key, render in figures)


def lookup(data, path):
    """The value at a key path: dotted keys, [i] list indices, [key=value] list items,
    [name] for a key that has dots in it."""
    for name, index in re.findall(r"([^.\[\]]+)|\[([^\]]+)\]", path):
        if name:
            data = data[name]
        elif "=" in index:
            key, wanted = index.split("=", 1)
            items = [item for item in data if str(item[key]) == wanted]
            if not items:
                raise KeyError(f"[{index}]")
            data = items[0]
        elif re.fullmatch(r"-?\d+", index):
            data = data[int(index)]
        else:
            data = data[index]
    return data


def value(figure, data):
    """The figure's value in its loaded results file."""
    if isinstance(figure.key, Derived):
        return figure.key.of(data)
    if isinstance(figure.key, tuple):
        return tuple(lookup(data, path) for path in figure.key)
    return lookup(data, figure.key)


def render(figure, v):
    """The figure's value as the doc should write it."""
    if callable(figure.render):
        return figure.render(v)
    return figure.render.format(*v) if isinstance(v, tuple) else figure.render.format(v)


def describe(key):
    """A key as a failure message names it."""
    if isinstance(key, Derived):
        return key.text
    return key if isinstance(key, str) else ", ".join(key)


# ---------------------------------------------------------------- renderings


def milli(fmt):
    """The value × 1000 (m → mm, s → ms), formatted."""
    return lambda v: fmt.format(1e3 * v)


def tens(n):
    """10⁶ for 1000000; other numbers as they are."""
    exponent = len(str(n)) - 1
    if exponent == 0 or n != 10 ** exponent:
        return str(n)
    return "10" + str(exponent).translate(str.maketrans("0123456789", "⁰¹²³⁴⁵⁶⁷⁸⁹"))


def word(n):
    """One for 1, as a sentence starts."""
    words = ["No", "One", "Two", "Three", "Four", "Five", "Six"]
    return words[n] if n < len(words) else str(n)


def goal(text):
    """A JSON goal ("<= 0.2 deg", ">= 10x faster per point") as the docs write it ("≤ 0.2°",
    "≥ 10×")."""
    text = text.replace("<= ", "≤ ").replace(">= ", "≥ ")
    text = re.sub(r"(\d)x faster .*", r"\1×", text)
    return text.replace(" deg", "°").replace(" us", " µs")


def verdict(met):
    return "met" if met else "missed"


def yes_no(met):
    return "yes" if met else "no"


def goal_met(v):
    """(goal, met) as "≤ 200 µs: met"."""
    return f"{goal(v[0])}: {verdict(v[1])}"


def day(date):
    """The day of an ISO date and time."""
    return date[:10]


def residual_mm(metres):
    return "< 0.0001 mm" if 1e3 * metres < 1e-4 else f"{1e3 * metres:.2f} mm"


def millimetres_in(reason):
    """The first "N.N mm" figure of a reason string, in mm."""
    return float(re.search(r"(\d+(?:\.\d+)?) mm", reason).group(1))


def reason_mm(reason):
    return f"{millimetres_in(reason):.1f} mm"


def found_best(v):
    """(found, best epsilon) of a grasp style as "2, 0.129", or "none"."""
    return "none" if v[0] == 0 else f"{v[0]}, {v[1]:.3f}"


def measured_ms(text):
    """A target's measured "36.1 ms" as "36 ms"."""
    return f"{float(text.split()[0]):.0f} ms"


def pose_views(d):
    """Objects × poses: the "all" group of pose.json's results is not an object."""
    return (len(d["results"]) - 1) * d["poses"]


def percent(rate):
    """A rate as a whole percent."""
    return f"{100 * rate:.0f}%"


def rate_wilson(v):
    """(rate, Wilson 95% interval) as "90% [60, 98]", whole percents."""
    rate, (low, high) = v
    return f"{percent(rate)} [{100 * low:.0f}, {100 * high:.0f}]"


def held_of(v):
    """(held, trials) as "59/60"."""
    return f"{v[0]}/{v[1]}"


def degrees_or_dash(degrees):
    """An orientation error, or "–" where there is none (null, or the sphere's 0 by its
    symmetry)."""
    return "–" if not degrees else f"{degrees:.2f}°"


def minus(text):
    """A rendering with the docs' minus sign (−, not -)."""
    return text.replace("-", "−")


def cm(metres):
    """A coordinate in cm, with the docs' minus sign."""
    return minus(f"{100 * metres:.1f} cm")


def yaw_deg(radians):
    return f"{math.degrees(radians):.0f}°"


def turned(why):
    """The "turned 99°" of a knocked-over trial's why."""
    return re.search(r"turned \d+°", why).group(0)


def objects_listed(names):
    """"cylinder,box,sphere,disk" as "cylinder, box, sphere and disk"."""
    *rest, last = names.split(",")
    return f"{', '.join(rest)} and {last}" if rest else last


# trials.jsonl: a list of trial records

def not_held(records):
    return [r for r in records if r["outcome"] != "held"]


def seed_range(records):
    """The records' seeds as "0-9" (if they run without a gap)."""
    seeds = sorted({r["config"]["seed"] for r in records})
    if seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}-{seeds[-1]}"
    return ",".join(map(str, seeds))


def places_per_object(records):
    """The number of seeds (places) each object ran at, if it is one number."""
    counts = {len({r["config"]["seed"] for r in records if r["object"] == obj})
              for obj in {r["object"] for r in records}}
    return counts.pop() if len(counts) == 1 else sorted(counts)


def failed_places(records):
    """How many trials were not held, and their places: sorted (object, seed)."""
    failed = not_held(records)
    return len(failed), sorted({(r["object"], r["config"]["seed"]) for r in failed})


def failed_places_text(v):
    count, places = v
    where = ", ".join(f"the {obj} at seed {seed}" for obj, seed in places)
    return (f"The {word(count).lower()} not held are {word(len(places)).lower()} "
            f"place{'s' if len(places) != 1 else ''}, {where}")


def pose_errors(records, quantity):
    return [r[quantity] for r in records if r[quantity] is not None]


def p90(values):
    """The 90th percentile, interpolated linearly (numpy's default)."""
    return statistics.quantiles(values, n=10, method="inclusive")[8]


# ================================================================ README.md

SEG = "summary.objects_against[estimator.segmentation]"    # per object and masks
SEG_ALL = "summary.variables[estimator.segmentation]"      # per masks
MASKS = (("label", "label"), ("colour", "color"))           # as tabled, as in the JSON
GRASP_TRIALS = "grasp/trials.jsonl"
BOTTLE_3 = "[name=bottle, seed 3, estimator.segmentation={}]"   # a record, by its masks
PLACES = "places/summary.json"
PLACES_TRIALS = "places/trials.jsonl"


def styles_of(obj):
    """The styles of an object's groups in grasp.json's summary.styles ("bottle, style 3")."""
    return Derived(f'N of summary.styles\' keys "{obj}, style N"',
                   lambda d: [key.rsplit(" ", 1)[1] for key in d["summary"]["styles"]
                              if key.startswith(f"{obj}, style ")])


add(README, "seeded random places on the table", GRASP_TRIALS,
    ("10 seeded random places", Derived("seeds per object", places_per_object),
     "{} seeded random places"),
    ("(seeds 0-9)", Derived("the range of config.seed", seed_range), "(seeds {})"))
add(README, "cameras at 15 Hz, 30 s runs", "grasp.json",
    ("two trials at a time", "workers", lambda n: f"{word(n).lower()} trials at a time"))
CLOSED_LOOP = "| object | held, label masks | held, colour masks | style |"
for obj in OBJECTS:
    g = f"{SEG}.{obj}"
    add(README, Row(CLOSED_LOOP, obj), "grasp.json",
        *((Cell(col), (f"{g}.{mode}.held", f"{g}.{mode}.trials"), held_of)
          for col, mode in ((2, "label"), (3, "color"))),
        (Cell(4), styles_of(obj), ", ".join),
        (Cell(5), (f"{g}.label.pose_error_mm", f"{g}.color.pose_error_mm"), "{:.2f} / {:.2f} mm"),
        (Cell(6), (f"{g}.label.real_time_factor", f"{g}.color.real_time_factor"),
         "{:.2f} / {:.2f}"))
add(README, Row(CLOSED_LOOP, "all"), "grasp.json",
    *((Cell(col), (f"{SEG_ALL}.{mode}.held", f"{SEG_ALL}.{mode}.trials",
                   f"targets[{t}].goal", f"targets[{t}].met"),
       lambda v: f"**{v[0]}/{v[1]}** (target {goal(v[2])}: {verdict(v[3])})")
      for col, mode, t in ((2, "label", 0), (3, "color", 1))),
    (Cell(5), (f"{SEG_ALL}.label.pose_error_mm", f"{SEG_ALL}.color.pose_error_mm"),
     "{:.2f} / {:.2f} mm"),
    (Cell(6, 0), (f"{SEG_ALL}.label.real_time_factor", "targets[2].goal", "targets[2].met"),
     lambda v: f"**{v[0]:.2f}** ({goal(v[1])}: {verdict(v[2])})"),
    (Cell(6, 1), (f"{SEG_ALL}.color.real_time_factor", "targets[3].met"),
     lambda v: f"**{v[0]:.2f}** ({verdict(v[1])})"))
add(README, "at the left edge of the places:", GRASP_TRIALS,
    ("The two not held are one place, the bottle at seed 3",
     Derived("the not-held records and their object, config.seed", failed_places),
     failed_places_text))
add(README, "before the grasp (label)", GRASP_TRIALS,
    ("knocked over before the grasp (label)", f"{BOTTLE_3.format('label')}.reason",
     "{} before the grasp (label)"),
    ("fell off the table (colour)", f"{BOTTLE_3.format('color')}.reason", "{} (colour)"))
add(README, "before the grasp (label)", PLACES,
    ("The 204-trial sweep", "trials", "The {}-trial sweep"))
add(README, 'of docs/results.md ("Sweeps") holds', PLACES,
    ("202 of 204", ("all.held", "all.trials"), "{} of {}"))
add(README, 'of docs/results.md ("Sweeps") holds', PLACES_TRIALS,
    ("seeds 0-33", Derived("the range of config.seed", seed_range), "seeds {}"))

add(README, "0.36° / 0.75 mm over the estimates found", "pose.json",
    ("0.36° / 0.75 mm", ("results.all.label.found_max_rotation_deg",
                         "results.all.label.found_max_translation_mm"), "{:.2f}° / {:.2f} mm"))
add(README, "0.30° / 0.65 mm on another", "pose_seed1.json",
    ("0.30° / 0.65 mm", ("results.all.label.found_max_rotation_deg",
                         "results.all.label.found_max_translation_mm"), "{:.2f}° / {:.2f} mm"))
add(README, "medians 0.038° / 0.078 mm", "pose.json",
    ("0.038°", "results.all.label.rotation_deg.median", "{:.3f}°"),
    ("0.078 mm", "results.all.label.translation_mm.median", "{:.3f} mm"))
add(README, "planning (all three styles)", "grasp_planning.json",
    ("80–150 ms",
     Derived("min, max of objects[*].median_seconds, to 10 ms",
             lambda d: [o["median_seconds"] for o in d["objects"]]),
     lambda v: f"{10 * round(100 * min(v))}–{10 * round(100 * max(v))} ms"))
add(README, "faster per point than kingdon's", "cga.json",
    ("3.1 µs", "results.drake_grasp.geometric_product_us", "{:.1f} µs"),
    ("10⁶ points", "points", lambda n: f"{tens(n)} points"),
    ("6.3 ns/point", "results.drake_grasp.motor_on_points_ns_per_point", "{:.1f} ns/point"),
    ("8.7×", "speedup_vs_kingdon_batched", "{:.1f}×"))
add(README, "a motor's log then exp 7.6 µs, Motor × Motor", "cga.json",
    ("7.6 µs", "results.drake_grasp.log_exp_us", "{:.1f} µs"))
add(README, "3.2 µs and a motor on one conformal point 3.4 µs", "cga.json",
    ("3.2 µs", "results.drake_grasp.motor_product_us", "{:.1f} µs"),
    ("3.4 µs", "results.drake_grasp.motor_on_conformal_point_us", "{:.1f} µs"),
    ("2.1, 23 and 3.6 µs", ("results.pygafro.log_exp_us", "results.pygafro.motor_product_us",
                            "results.pygafro.motor_on_conformal_point_us"),
     lambda v: f"{v[0]:.1f}, {v[1]:.0f} and {v[2]:.1f} µs"))
add(README, "fingertips agree to", "hand.json",
    ("2e-16 m", "max_deviation_m", "{:.0e} m"),
    ("10⁴", "configurations", tens))
add(README, "configurations take", "hand.json",
    ("0.24 µs", "results.cga_fingertips_batched_us_per_config", "{:.2f} µs"),
    ("24×", "speedup_batched_vs_plant", "{:.0f}×"))

TARGETS = "| object | catalogue (s) | feasible targets (styles) |"
for obj in OBJECTS:
    c = f"catalogues[object={obj}]"
    add(README, Row(TARGETS, obj), "grasp_planning.json",
        (Cell(2), f"{c}.median_seconds", "{:.2f}"),
        (Cell(3), (f"{c}.targets", f"{c}.styles"),
         lambda v: f"{v[0]} ({', '.join(map(str, v[1]))}"),
        (Cell(4), f"{c}.residual_max_m", residual_mm),
        (Cell(5), f"{c}.closed_form_max_m", milli("{:.1f} mm")))

add(README, "Measured with `benchmarks/bench_pose.py`", "pose.json",
    ("5 objects × 50 random poses", ("results", "poses"),
     lambda v: f"{len(v[0]) - 1} objects × {v[1]} random poses"))
POSE = "| masks | median rotation / translation |"
add(README, POSE, "pose.json", ("(of 250)", Derived("objects × poses", pose_views), "(of {})"))
for label, mode in (("label, cold start", "label"), ("colour with noise (σ", "color-noise"),
                    ("colour with noise, tracking", "noise-track")):
    b = f"results.all.{mode}"
    add(README, Row(POSE, label), "pose.json",
        (Cell(2, 0), f"{b}.rotation_deg.median", "{:.3f}°"),
        (Cell(2, 1), f"{b}.translation_mm.median", "{:.3f} mm"),
        (Cell(4), (f"{b}.degenerate", f"{b}.not_found_otherwise"), lambda v: str(sum(v))))
    if mode == "noise-track":
        add(README, Row(POSE, label), "pose.json",
            (Cell(3, 0), f"{b}.rotation_deg.max", "{:.2f}°"),
            (Cell(3, 1), f"{b}.translation_mm.max", "{:.2f} mm"),
            (Cell(5), (f"{b}.optimisation_ms.median", f"{b}.segmentation_ms"),
             "{:.0f} ms + {:.1f} ms segmentation"))
    else:
        add(README, Row(POSE, label), "pose.json",
            (Cell(5), f"{b}.optimisation_ms.median", "{:.0f} ms"))
add(README, Row(POSE, "colour with noise (σ"), "pose.json", ("σ = 2", "noise_sigma", "σ = {:g}"))

LOOP = "rows[executor=one process, one by one]"
WORKER_1 = "rows[executor=process executor, 1 worker]"
WORKERS_2 = "rows[executor=process executor, 2 workers]"
DASK = "rows[executor=Dask LocalCluster, 2 workers]"
add(README, "the trials per hour of one worker", "sweep.json",
    ("1.99× the trials per hour of one worker", f"{WORKERS_2}.ratio_to_one_worker",
     "{:.2f}× the trials per hour of one worker"),
    ("(2.00× those of one process", f"{WORKERS_2}.ratio", "({:.2f}× those of one process"))
add(README, "2-worker Dask", "sweep.json",
    ("`LocalCluster` 1.59×", f"{DASK}.ratio_to_one_worker", "`LocalCluster` {:.2f}×"))

# ================================================================ docs/results.md
# ---------------------------------------------------------------- CGA core (issue 2)

add(RESULTS_MD, "runs `benchmarks/bench_cga.py`", "cga.json",
    ("10⁶ points", "points", lambda n: f"{tens(n)} points"),
    ("21 repeats", "repeats", "{} repeats"))
add(RESULTS_MD, "writes `benchmarks/results/cga.json`)", "cga.json",
    ("Python 3.11.7", "machine.python", "Python {}"),
    ("numpy 2.4.6", "machine.numpy", "numpy {}"),
    ("kingdon 3.0.0", "results.kingdon.version", "kingdon {}"))
add(RESULTS_MD, "pygafro 1.3.5 (the C++", "cga.json",
    ("pygafro 1.3.5", "results.pygafro.version", "pygafro {}"))
add(RESULTS_MD, "of 2026-12-25, with clifford", "cga.json",
    ("clifford 1.5.1", "results.clifford.version", "clifford {}"),
    ("2026-12-25", "date", day))
CGA = "| measurement | drake-grasp | kingdon | clifford | gafro |"
add(RESULTS_MD, Row(CGA, "one dense geometric product"), "cga.json",
    (Cell(2), "results.drake_grasp.geometric_product_us", "{:.3g} µs"),
    (Cell(3), "results.kingdon.geometric_product_us", "{:.3g} µs"),
    (Cell(4), "results.clifford.geometric_product_us", "{:.3g} µs"),
    (Cell(6), "targets[0].goal", goal),
    (Cell(7), "targets[0].met", yes_no))
add(RESULTS_MD, Row(CGA, "one motor on one point (`transform_points`)"), "cga.json",
    (Cell(2), "results.drake_grasp.motor_on_point_us", "{:.3g} µs"),
    (Cell(3), "results.kingdon.motor_on_point_us", "{:.3g} µs"),
    (Cell(4), "results.clifford.motor_on_point_us", "{:.3g} µs"),
    (Cell(6), "targets[1].goal", goal),
    (Cell(7), "targets[1].met", yes_no))
add(RESULTS_MD, Row(CGA, "one motor on one point (`sandwich"), "cga.json",
    (Cell(2), "results.drake_grasp.motor_sandwich_on_point_us", "{:.3g} µs"))
add(RESULTS_MD, Row(CGA, "one motor on 10⁶ points"), "cga.json",
    (Cell(2), "results.drake_grasp.motor_on_points_ns_per_point", "{:.3g} ns/point"),
    (Cell(3), "results.kingdon.motor_on_points_ns_per_point", "{:.3g} ns/point"),
    (Cell(6), "targets[2].goal", goal),
    (Cell(7), ("targets[2].met", "speedup_vs_kingdon_batched"),
     lambda v: f"{yes_no(v[0])}: {v[1]:.1f}×"))
for label, metric, index in (("a motor's log, then exp", "log_exp_us", 3),
                             ("Motor × Motor", "motor_product_us", 4),
                             ("a motor on one conformal point", "motor_on_conformal_point_us",
                              5)):
    add(RESULTS_MD, Row(CGA, label), "cga.json",
        (Cell(2), f"results.drake_grasp.{metric}", "{:.3g} µs"),
        (Cell(5), f"results.pygafro.{metric}", "{:.3g} µs"),
        (Cell(6), f"targets[{index}].goal", goal),
        (Cell(7), f"targets[{index}].met", yes_no))
add(RESULTS_MD, "and 1.5e-10 (its log then exp", "cga.json",
    ("1.5e-10", "results.pygafro.max_deviation_from_ours.log_exp", "{:.1e}"))
add(RESULTS_MD, "its results agree with ours to", "cga.json",
    ("9e-16 m", "results.kingdon.max_deviation_from_ours_m", "{:.0e} m"))
# Not checked here (issues 2 and 20): docs/results.md's ranges over other runs of
# bench_cga (47-248 µs, 10.7×-12.9×, 9.0-10 and 86-104 ns/point, 6.3-9.6 and 55-59
# ns/point, 6.1×-8.7×, the slow state's figures, 0.9-1.6×, 3.1-3.5×, 23-45 µs, the old
# code's 135-176 µs and the rest of that interleaved pair: runs whose JSON was not kept),
# "about 1 µs per array operation", "1.6×" (the machine's two states); README's
# "10.7–12.9× in issue 2's runs" (cga.json's history).

# ---------------------------------------------------------------- hand (issue 3)

add(RESULTS_MD, "runs `benchmarks/bench_hand.py`", "hand.json",
    ("10⁴ random configurations", "configurations", lambda n: f"{tens(n)} random configurations"))
add(RESULTS_MD, "writes `benchmarks/results/hand.json`)", "hand.json",
    ("drake 1.51.1", "machine.drake", "drake {}"),
    ("2026-12-13", "date", day))
HAND = "| measurement | result | target |"
add(RESULTS_MD, Row(HAND, "CGA fingertips, one configuration"), "hand.json",
    (Cell(2), "results.cga_fingertips_one_us", "{:.1f} µs"),
    (Cell(3), ("targets[1].goal", "targets[1].met"), goal_met))
add(RESULTS_MD, Row(HAND, "CGA `forward`, one configuration"), "hand.json",
    (Cell(2), "results.cga_forward_one_us", "{:.0f} µs"),
    (Cell(3), ("targets[2].goal", "targets[2].met"), goal_met))
add(RESULTS_MD, Row(HAND, "CGA fingertips, 10⁴ configurations batched"), "hand.json",
    (Cell(2), "results.cga_fingertips_batched_us_per_config", "{:.3f} µs"))
add(RESULTS_MD, Row(HAND, "MultibodyPlant SetPositions"), "hand.json",
    (Cell(2), "results.plant_loop_us_per_config", "{:.2f} µs"))
add(RESULTS_MD, Row(HAND, "ratio plant / batched CGA"), "hand.json",
    (Cell(2), "speedup_batched_vs_plant", "{:.0f}×"),
    (Cell(3), ("targets[0].goal", "targets[0].met"), goal_met))
add(RESULTS_MD, "for four kinematics evaluations", "hand.json",
    ("5.9 µs", "results.plant_loop_us_per_config", "{:.1f} µs"))

# ---------------------------------------------------------------- grasp planning (issue 4)

add(RESULTS_MD, "all three styles per object", "grasp_planning.json",
    ("median of 5", "repeats", "median of {}"))
add(RESULTS_MD, "writes `benchmarks/results/grasp_planning.json`)", "grasp_planning.json",
    ("2026-12-24", "date", day))
PLANNING = "| object | time (ms) | style 1: found, best ε |"
for obj in OBJECTS:
    o = f"objects[object={obj}]"
    add(RESULTS_MD, Row(PLANNING, obj), "grasp_planning.json",
        (Cell(2), f"{o}.median_seconds", milli("{:.0f}")),
        *((Cell(2 + s), (f"{o}.styles.{s}.found", f"{o}.styles.{s}.best_epsilon"), found_best)
          for s in (1, 2, 3)))
add(RESULTS_MD, "the cup's best grasp is its ring", "grasp_planning.json",
    ("epsilon 0.144", "objects[object=cup].styles.1.best_epsilon", "epsilon {:.3f}"))
add(RESULTS_MD, "the cylinder took", "grasp_planning.json",
    ("≤ 200 ms per object: met", ("targets[0].goal", "targets[0].met"),
     lambda v: f"{goal(v[0])} per object: {verdict(v[1])}"),
    ("slowest 153 ms (the bottle",
     Derived("slowest_seconds, the object of the largest objects[*].median_seconds",
             lambda d: (d["slowest_seconds"],
                        max(d["objects"], key=lambda o: o["median_seconds"])["object"])),
     lambda v: f"slowest {1e3 * v[0]:.0f} ms (the {v[1]}"),
    ("the cylinder took 131 ms", "objects[object=cylinder].median_seconds",
     milli("the cylinder took {:.0f} ms")))

# ---------------------------------------------------------------- grasp targets (issue 5)

add(RESULTS_MD, "without its cache", "grasp_planning.json",
    ("median of 2", "repeats", lambda n: f"median of {max(1, n // 2)}"),
    ("2026-12-24", "date", day))
CATALOGUE = "| object | catalogue (s) | feasible targets | median / max residual (mm) |"
for obj in OBJECTS:
    c = f"catalogues[object={obj}]"
    add(RESULTS_MD, Row(CATALOGUE, obj), "grasp_planning.json",
        (Cell(2), f"{c}.median_seconds", "{:.2f}"),
        (Cell(3), (f"{c}.targets", f"{c}.styles"),
         lambda v: f"{v[0]} (style{'s' if len(v[1]) > 1 else ''} {', '.join(map(str, v[1]))}"),
        (Cell(4, 0), f"{c}.residual_median_m", milli("{:.4f}")),
        (Cell(4, 1), f"{c}.residual_max_m", milli("{:.4f}")),
        (Cell(5), f"{c}.closed_form_max_m", milli("{:.1f}")))
add(RESULTS_MD, Row(CATALOGUE, "box"), "grasp_planning.json",
    ("7.5 mm", "catalogues[object=box].reasons.1", reason_mm))
add(RESULTS_MD, "Target ≤ 1 s", "grasp_planning.json",
    ("≤ 1 s", "targets[1].goal", goal),
    ("missed, slowest 2.64 s (the box",
     Derived("targets[1].met, the largest catalogues[*].median_seconds and its object",
             lambda d: (d["targets"][1]["met"],
                        *max((c["median_seconds"], c["object"]) for c in d["catalogues"]))),
     lambda v: f"{verdict(v[0])}, slowest {v[1]:.2f} s (the {v[2]}"))
add(RESULTS_MD, "alone lands", "grasp_planning.json",
    ("15–25 mm",
     Derived("min, max of catalogues[*].closed_form_max_m",
             lambda d: [c["closed_form_max_m"] for c in d["catalogues"]]),
     lambda v: f"{1e3 * min(v):.0f}–{1e3 * max(v):.0f} mm"))
add(RESULTS_MD, "brings every feasible one", "grasp_planning.json",
    ("within 0.17 mm",
     Derived("max of catalogues[*].residual_max_m",
             lambda d: max(c["residual_max_m"] for c in d["catalogues"])),
     milli("within {:.2f} mm")))

# ---------------------------------------------------------------- pose estimation (issue 6)

add(RESULTS_MD, "benchmarks/bench_pose.py` (", "pose.json", ("seed 0", "seed", "seed {}"))
add(RESULTS_MD, "**Poses.**", "pose.json",
    ("Five objects × 50 random poses", ("results", "poses"),
     lambda v: f"{word(len(v[0]) - 1)} objects × {v[1]} random poses"))
add(RESULTS_MD, "adds Gaussian noise of", "pose.json", ("σ = 2", "noise_sigma", "σ = {:g}"))
ACCURACY = "| masks | rotation median / p95 / max |"
for label, mode, ms in (("label, cold start", "label", "{:.0f}"),
                        ("label, tracking", "label-track", "{:.1f}"),
                        ("colour, cold start", "color", "{:.0f}"),
                        ("noisy colour, cold start", "color-noise", "{:.0f}"),
                        ("noisy colour, tracking", "noise-track", "{:.1f}")):
    b = f"results.all.{mode}"
    add(RESULTS_MD, Row(ACCURACY, label), "pose.json",
        (Cell(2, 0), f"{b}.rotation_deg.median", "{:.3f}°"),
        (Cell(2, 1), f"{b}.rotation_deg.p95", "{:.3f}°"),
        (Cell(2, 2), f"{b}.rotation_deg.max", "{:.2f}°"),
        (Cell(3, 0), f"{b}.translation_mm.median", "{:.3f}"),
        (Cell(3, 1), f"{b}.translation_mm.p95", "{:.3f}"),
        (Cell(3, 2), f"{b}.translation_mm.max", "{:.2f} mm"),
        (Cell(4), f"{b}.within_paper", lambda v: f"{100 * v:.0f}%"),
        (Cell(5, 0), f"{b}.degenerate", "{}"),
        (Cell(5, 1), f"{b}.not_found_otherwise", "{}"),
        (Cell(6, 0), f"{b}.optimisation_ms.median", ms),
        (Cell(6, 1), f"{b}.optimisation_ms.p95", ms + " ms"))
add(RESULTS_MD, Row(ACCURACY, "label, cold start"), "pose.json",
    ("of 250", Derived("objects × poses", pose_views), "of {}"))
SEEDS = "| masks, seed | rotation median / max |"
for label, mode, ms in (("label, cold start", "label", "{:.0f} ms"),
                        ("noisy colour, cold start", "color-noise", "{:.0f} ms"),
                        ("noisy colour, tracking", "noise-track", "{:.1f} ms")):
    for seed, source in ((0, "pose.json"), (1, "pose_seed1.json")):
        b = f"results.all.{mode}"
        add(RESULTS_MD, Row(SEEDS, f"{label}, seed {seed}"), source,
            (Cell(2, 0), f"{b}.rotation_deg.median", "{:.3f}°"),
            (Cell(2, 1), f"{b}.rotation_deg.max", "{:.2f}°"),
            (Cell(3, 0), f"{b}.translation_mm.median", "{:.3f}"),
            (Cell(3, 1), f"{b}.translation_mm.max", "{:.2f} mm"),
            (Cell(4, 0), f"{b}.found_max_rotation_deg", "{:.2f}°"),
            (Cell(4, 1), f"{b}.found_max_translation_mm", "{:.2f} mm"),
            (Cell(5, 0), f"{b}.not_found_otherwise", "{}"),
            (Cell(5, 1), f"{b}.degenerate", "{}"),
            (Cell(6), f"{b}.optimisation_ms.median", ms))
add(RESULTS_MD, "through. The large maxima", "pose_seed1.json",
    ("18.04° / 14.17 mm, a cup", ("results.cup.label.rotation_deg.max",
                                  "results.cup.label.translation_mm.max"),
     "{:.2f}° / {:.2f} mm, a cup"),
    ("5.25° / 1.05 mm, a cylinder", ("results.cylinder.label.rotation_deg.max",
                                     "results.cylinder.label.translation_mm.max"),
     "{:.2f}° / {:.2f} mm, a cylinder"))
add(RESULTS_MD, "translation (≤ 2 mm: ", "pose_seed1.json",
    ("14.17 mm", "results.all.color-noise.translation_mm.max", "{:.2f} mm"))
PER_OBJECT = "| object | max rotation | max translation | median time |"
for obj in POSE_OBJECTS:
    b = f"results.{obj}.label"
    add(RESULTS_MD, Row(PER_OBJECT, obj), "pose.json",
        (Cell(2), f"{b}.rotation_deg.max", "{:.2f}°"),
        (Cell(3), f"{b}.translation_mm.max", "{:.2f} mm"),
        (Cell(4), f"{b}.optimisation_ms.median", "{:.0f} ms"))
add(RESULTS_MD, "The box's maximum is one failed search", "pose.json",
    ("pose 24", "results.box.label.worst_rotation_pose", "pose {}"))
add(RESULTS_MD, "Segmentation takes", "pose.json",
    ("0.15 ms", "results.all.label.segmentation_ms", "{:.2f} ms"),
    ("3.6–4.8 ms", ("results.all.color.segmentation_ms", "results.all.color-noise.segmentation_ms"),
     lambda v: f"{min(v):.1f}–{max(v):.1f} ms"))
add(RESULTS_MD, "Rendering a pair in Drake takes", "pose.json",
    ("12.3 ms", "rendering_ms.label", "{:.1f} ms"),
    ("40.4 ms", "rendering_ms.color", "{:.1f} ms"))
ISSUE_6 = "| target (issue 6) | goal | measured |"
for label, t, quantity in (("label masks, max rotation", 0, "label.rotation_deg"),
                           ("label masks, max translation", 1, "label.translation_mm"),
                           ("noisy colour masks, max rotation", 2, "color-noise.rotation_deg"),
                           ("noisy colour masks, max translation", 3,
                            "color-noise.translation_mm")):
    add(RESULTS_MD, Row(ISSUE_6, label), "pose.json",
        (Cell(2), f"targets[{t}].goal", goal),
        (Cell(3), f"results.all.{quantity}.max", "{:.2f}°" if t % 2 == 0 else "{:.2f} mm"),
        (Cell(4), f"targets[{t}].met", verdict))
for label, t, mode in (("tracked, label masks", 4, "label-track"),
                       ("tracked, noisy colour", 6, "noise-track")):
    add(RESULTS_MD, Row(ISSUE_6, label), "pose.json",
        (Cell(2, 0), f"targets[{t}].goal", goal),
        (Cell(2, 1), f"targets[{t + 1}].goal", goal),
        (Cell(3, 0), f"results.all.{mode}.rotation_deg.max", "{:.2f}°"),
        (Cell(3, 1), f"results.all.{mode}.translation_mm.max", "{:.2f} mm"),
        (Cell(4, 0), f"targets[{t}].met", verdict),
        (Cell(4, 1), f"targets[{t + 1}].met", verdict))
add(RESULTS_MD, Row(ISSUE_6, "tracking, p95 per pair"), "pose.json",
    (Cell(2), "targets[8].goal", goal),
    (Cell(3), "targets[8].measured", measured_ms),
    ("median 22–25 ms",
     Derived("optimisation_ms.median + segmentation_ms of results.all.{label,noise}-track",
             lambda d: [d["results"]["all"][m]["optimisation_ms"]["median"]
                        + d["results"]["all"][m]["segmentation_ms"]
                        for m in ("label-track", "noise-track")]),
     lambda v: f"median {min(v):.0f}–{max(v):.0f} ms"),
    (Cell(4), "targets[8].met", verdict))
add(RESULTS_MD, Row(ISSUE_6, "cold start, p95 per pair"), "pose.json",
    (Cell(2), "targets[9].goal", goal),
    (Cell(3), "targets[9].measured", measured_ms),
    ("median 206 ms", "results.all.label.optimisation_ms.median", "median {:.0f} ms"),
    (Cell(4), "targets[9].met", verdict))
add(RESULTS_MD, "The worst found label case is the disk", "pose.json",
    ("0.36°", "results.disk.label.rotation_deg.max", "{:.2f}°"))
add(RESULTS_MD, "**Failed searches.**", "pose.json",
    ("One box view in 250",
     Derived("results.box.label.not_found_otherwise, objects × poses",
             lambda d: (d["results"]["box"]["label"]["not_found_otherwise"], pose_views(d))),
     lambda v: f"{word(v[0])} box view in {v[1]}"),
    ("pose 24", "results.box.label.worst_rotation_pose", "pose {}"))
add(RESULTS_MD, "The worst tracked case", "pose.json",
    ("1.18°", "results.cylinder.label-track.rotation_deg.max", "{:.2f}°"))
add(RESULTS_MD, "the cold-start median was", "pose.json",
    ("206 ms", "results.all.label.optimisation_ms.median", "{:.0f} ms"))
add(RESULTS_MD, "and 364 ms.", "pose.json", ("364 ms", "targets[9].measured", measured_ms))
add(RESULTS_MD, "contour samples lie on it", "pose.json",
    ("32 ms", "results.bottle.label-track.optimisation_ms.median", "{:.0f} ms"),
    ("306 ms", "results.bottle.label.optimisation_ms.median", "{:.0f} ms"))
add(RESULTS_MD, "The convex objects track in", "pose.json",
    ("20–21 ms",
     Derived("min, max of optimisation_ms.median of results.{cylinder,box,disk,cup}"
             ".{label,noise}-track",
             lambda d: [d["results"][o][m]["optimisation_ms"]["median"]
                        for o in ("cylinder", "box", "disk", "cup")
                        for m in ("label-track", "noise-track")]),
     lambda v: f"{min(v):.0f}–{max(v):.0f} ms"))

# ---------------------------------------------------------------- closed loop (issue 7)

add(RESULTS_MD, "Command: `.venv/bin/python benchmarks/bench_grasp.py` (run of", "grasp.json",
    ("2026-12-16", "date", day))
add(RESULTS_MD, "and writes `benchmarks/results/grasp.json`", "grasp.json",
    ("two trials at a time", "workers", lambda n: f"{word(n).lower()} trials at a time"))
add(RESULTS_MD, "**Trials.**", GRASP_TRIALS,
    ("10 seeded random places", Derived("seeds per object", places_per_object),
     "{} seeded random places"),
    ("(seeds 0-9", Derived("the range of config.seed", seed_range), "(seeds {}"))
add(RESULTS_MD, "cameras at 15 Hz:", "grasp.json",
    ("120 trials", "summary.trials", "{} trials"))
LOOP_TABLE = "| object, masks | held | rate [Wilson 95%] | style |"
for obj in (*OBJECTS, "all"):
    for label, mode in MASKS:
        g = f"{SEG_ALL}.{mode}" if obj == "all" else f"{SEG}.{obj}.{mode}"
        add(RESULTS_MD, Row(LOOP_TABLE, f"{obj}, {label}"), "grasp.json",
            (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
            (Cell(3), (f"{g}.rate", f"{g}.interval_95"), rate_wilson),
            (Cell(5, 0), f"{g}.pose_error_mm", "{:.2f} mm"),
            (Cell(5, 1), f"{g}.pose_error_deg", degrees_or_dash),
            (Cell(6), f"{g}.real_time_factor", "{:.2f}"))
        if obj != "all":
            add(RESULTS_MD, Row(LOOP_TABLE, f"{obj}, {label}"), "grasp.json",
                (Cell(4), styles_of(obj), ", ".join))
ISSUE_7 = "| target (issue 7) | goal | measured |"
for t, label in enumerate(("held, label masks", "held, colour masks",
                           "real-time factor, label masks", "real-time factor, colour masks")):
    add(RESULTS_MD, Row(ISSUE_7, label), "grasp.json",
        (Cell(2), f"targets[{t}].goal", goal),
        (Cell(3), f"targets[{t}].measured", "{}"),
        (Cell(4), f"targets[{t}].met", verdict))
add(RESULTS_MD, "The two not held are one place", GRASP_TRIALS,
    ("The two not held are one place, the bottle at seed 3",
     Derived("the not-held records and their object, config.seed", failed_places),
     failed_places_text),
    ("x = −5.0 cm", f"{BOTTLE_3.format('label')}.position[0]", lambda x: f"x = {cm(x)}"),
    ("y = 12.4 cm", f"{BOTTLE_3.format('label')}.position[1]", lambda y: f"y = {cm(y)}"))
add(RESULTS_MD, "with label masks the hand knocked it over", GRASP_TRIALS,
    ("108°", f"{BOTTLE_3.format('label')}.yaw", yaw_deg),
    ("(turned 99°)", f"{BOTTLE_3.format('label')}.why", lambda why: f"({turned(why)})"))
add(RESULTS_MD, "It is the first of the two failures", GRASP_TRIALS,
    ("it fell off the table", f"{BOTTLE_3.format('color')}.reason", "it {}"))
add(RESULTS_MD, "It is the first of the two failures", PLACES,
    ("two failures of the 204-trial sweep", ("outcomes.not held", "trials"),
     lambda v: f"{word(v[0]).lower()} failures of the {v[1]}-trial sweep"))
add(RESULTS_MD, "took 19 s to done", GRASP_TRIALS,
    ("against 9.0 s now",
     Derived("the median sim_time_s of the bottle's records",
             lambda d: statistics.median(r["sim_time_s"] for r in d if r["object"] == "bottle")),
     "against {:.1f} s now"))

# ---------------------------------------------------------------- memory (issue 13)

add(RESULTS_MD, "benchmarks/bench_memory.py`:", "memory.json", ("20 runs", "runs", "{} runs"))
add(RESULTS_MD, "with the fix taken out", "memory.json",
    ("321.5 MiB", "rss_mib[0]", "{:.1f} MiB"),
    ("324.4 MiB", "rss_mib[-1]", "{:.1f} MiB"),
    ("2.9 MiB", "growth_mib", "{:.1f} MiB"),
    ("19 runs", "runs", lambda n: f"{n - 1} runs"),
    ("0.15 MiB a run", ("growth_mib", "runs"), lambda v: f"{v[0] / (v[1] - 1):.2f} MiB a run"),
    ("target ≤ 20 MiB: met", ("targets[0].goal", "targets[0].met"),
     lambda v: f"target {goal_met(v)}"),
    ("every run held", "held", lambda held: "every run held" if all(held) else "not all held"))
add(RESULTS_MD, "loads the libraries and the renderer", "memory.json",
    ("168 → 322 MiB", ("rss_before_mib", "rss_mib[0]"), "{:.0f} → {:.0f} MiB"))

# ---------------------------------------------------------------- sweeps (issue 14)

add(RESULTS_MD, "the same trials through each", "sweep.json",
    ("16 trials, the cylinder, box, sphere and disk at seeds 0-3", ("trials", "objects", "seeds"),
     lambda v: f"{v[0]} trials, the {objects_listed(v[1])} at seeds {v[2]}"))
THROUGHPUT = "| way of running | trials (held) | seconds | trials/hour |"
for label, row in (("one process, one by one", LOOP), ("process executor, 1 worker", WORKER_1),
                   ("process executor, 2 workers", WORKERS_2),
                   ("Dask `LocalCluster`, 2 workers", DASK)):
    add(RESULTS_MD, Row(THROUGHPUT, label), "sweep.json",
        (Cell(2), (f"{row}.trials", f"{row}.held"), "{} ({})"),
        (Cell(3), f"{row}.seconds", "{:.0f}"),
        (Cell(4), f"{row}.trials_per_hour", "{:.0f}"),
        (Cell(5), f"{row}.ratio", "{:.2f}"),
        (Cell(6), f"{row}.ratio_to_one_worker", "{:.2f}"))
add(RESULTS_MD, "Target: 2 process workers", "sweep.json",
    ("at least 1.7× one worker: met, 1.99×",
     ("targets[0].goal", "targets[0].met", f"{WORKERS_2}.ratio_to_one_worker"),
     lambda v: f"at least {goal(v[0]).removeprefix('≥ ').removesuffix('x')}× one worker: "
               f"{verdict(v[1])}, {v[2]:.2f}×"))
add(RESULTS_MD, "nothing measurable against the loop", "sweep.json",
    ("against the loop (1.00×)", f"{WORKER_1}.ratio", "against the loop ({:.2f}×)"),
    ("Dask took 1.5 s a trial more", "dask_overhead_per_trial_s",
     "Dask took {:.1f} s a trial more"))
add(RESULTS_MD, "interrupted and resumed**", PLACES,
    ("A 204-trial sweep", "trials", "A {}-trial sweep"))
add(RESULTS_MD, "interrupted and resumed**", PLACES_TRIALS,
    ("seeds 0-33", Derived("the range of config.seed", seed_range), "seeds {}"))
add(RESULTS_MD, "The second run said", PLACES,
    ('said "204 trials', "trials", 'said "{} trials'))
add(RESULTS_MD, "distinct keys, so no finished trial ran twice", PLACES_TRIALS,
    ("has 204 lines with 204 distinct keys",
     Derived("the records, their distinct keys", lambda d: (len(d), len({r["key"] for r in d}))),
     "has {} lines with {} distinct keys"))
add(RESULTS_MD, "the bottles and cups, last, are the slowest", PLACES_TRIALS,
    ("(50 min of trials", Derived("the sum of wall_time_s, in min",
                                  lambda d: sum(r["wall_time_s"] for r in d) / 60),
     "({:.0f} min of trials"))
PLACES_TABLE = "| object | held | rate [Wilson 95%] | median pose error at the grasp |"
for obj in (*OBJECTS, "all"):
    g = "all" if obj == "all" else f"objects.{obj}"
    add(RESULTS_MD, Row(PLACES_TABLE, obj), PLACES,
        (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
        (Cell(3), (f"{g}.rate", f"{g}.interval_95"), rate_wilson),
        (Cell(4, 0), f"{g}.pose_error_mm", "{:.2f} mm"),
        (Cell(4, 1), f"{g}.pose_error_deg", degrees_or_dash),
        (Cell(5), f"{g}.real_time_factor", "{:.2f}"))
add(RESULTS_MD, "90th percentile", PLACES_TRIALS,
    ("over the 204", Derived("the records with a pose_error_mm",
                             lambda d: len(pose_errors(d, "pose_error_mm"))), "over the {}"),
    ("median 0.24 mm / 0.11°",
     Derived("the median pose_error_mm, pose_error_deg of the records",
             lambda d: tuple(statistics.median(pose_errors(d, q))
                             for q in ("pose_error_mm", "pose_error_deg"))),
     "median {:.2f} mm / {:.2f}°"),
    ("90th percentile 1.12 mm", Derived("the 90th percentile of pose_error_mm of the records",
                                        lambda d: p90(pose_errors(d, "pose_error_mm"))),
     "90th percentile {:.2f} mm"))
add(RESULTS_MD, "0.45°, largest", PLACES_TRIALS,
    ("0.45°, largest 6.76 mm / 2.64°",
     Derived("the 90th percentile of pose_error_deg, the max pose_error_mm, pose_error_deg",
             lambda d: (p90(pose_errors(d, "pose_error_deg")),
                        max(pose_errors(d, "pose_error_mm")),
                        max(pose_errors(d, "pose_error_deg")))),
     "{:.2f}°, largest {:.2f} mm / {:.2f}°"))
PLACES_3 = "[name=bottle, seed 3]"
PLACES_29 = "[name=bottle, seed 29]"
add(RESULTS_MD, "at seeds never run before", PLACES_TRIALS,
    ("The two grasps not held are bottles",
     Derived("the not-held records and their objects",
             lambda d: (len(not_held(d)), sorted({r["object"] for r in not_held(d)}))),
     lambda v: f"The {word(v[0]).lower()} grasps not held are "
               f"{', '.join(obj + 's' for obj in v[1])}"))
add(RESULTS_MD, "ran seeds drawn from one generator", PLACES_TRIALS,
    ("not seeds 0-33", Derived("the range of config.seed", seed_range), "not seeds {}"),
    ("seed 3 (x = −5.0 cm, y = 12.4 cm",
     (f"{PLACES_3}.config.seed", f"{PLACES_3}.position[0]", f"{PLACES_3}.position[1]"),
     lambda v: f"seed {v[0]} (x = {cm(v[1])}, y = {cm(v[2])}"))
add(RESULTS_MD, "knocked over before the grasp", PLACES_TRIALS,
    ("yaw 108°", f"{PLACES_3}.yaw", lambda yaw: f"yaw {yaw_deg(yaw)}"),
    ("knocked over before the grasp (turned 99°)", (f"{PLACES_3}.reason", f"{PLACES_3}.why"),
     lambda v: f"{v[0]} before the grasp ({turned(v[1])})"),
    ("seed 29 (x = −5.4 cm", (f"{PLACES_29}.config.seed", f"{PLACES_29}.position[0]"),
     lambda v: f"seed {v[0]} (x = {cm(v[1])}"))
add(RESULTS_MD, "Both stand at the left edge", PLACES_TRIALS,
    ("y = 15.1 cm) fell off the table", (f"{PLACES_29}.position[1]", f"{PLACES_29}.reason"),
     lambda v: f"y = {cm(v[0])}) {v[1]}"))
add(RESULTS_MD, "(the only style the bottle had then)", PLACES_TRIALS,
    ("chose style 3", Derived("the styles of the not-held records",
                              lambda d: sorted({r["style"] for r in not_held(d)})),
     lambda v: f"chose style {', '.join(map(str, v))}"))

# ---------------------------------------------------------------- generality (issue 15)

GEN16 = "generality_issue16.json"          # the run again after issue 16

def styles_text(styles):
    """{"1": 6, "3": 19} as "1: 6, 3: 19"."""
    return ", ".join(f"{k}: {v}" for k, v in sorted(styles.items())) or "–"


def signed_mm(metres):
    """A depth in mm with the docs' minus sign: "−3.12 mm"."""
    return minus(f"{1e3 * metres:.2f} mm")


def family_cells(family):
    """The figures of a family's planning row: objects with a target, hand first, styles,
    median / max seconds, the deepest kept target."""
    f = f"families.{family}"
    return [(Cell(2), (f"{f}.feasible", f"{f}.objects"), held_of),
            (Cell(3), f"{f}.hand_first", "{}"),
            (Cell(4), f"{f}.styles", styles_text),
            (Cell(5, 0), f"{f}.median_seconds", "{:.2f}"),
            (Cell(5, 1), f"{f}.max_seconds", "{:.2f} s"),
            (Cell(6), f"{f}.deepest_m", signed_mm)]


PLANNING = "| family | objects with a feasible target |"
LOOP = "| family | held | refused (no feasible target) |"
for family in ("superellipsoid", "revolution", "box", "extrusion"):
    add(RESULTS_MD, Row(PLANNING, family), "generality.json", *family_cells(family))
    add(RESULTS_MD, Row(LOOP, family), "generality.json",
        (Cell(2), (f"loop.families.{family}.held", f"loop.families.{family}.trials"),
         held_of))
    add(RESULTS_MD, Row(LOOP, family), "generality.json",
        (Cell(3), Derived(f"trials of the {family} family that did not run",
                          lambda d, family=family: sum(
                              g["trials"] - g["ran"] for name, g in
                              d["loop"]["summary"]["objects"].items()
                              if name.rsplit("_", 1)[0] == family)), "{}"))
add(RESULTS_MD, Row(LOOP, "all"), "generality.json",
    (Cell(2), ("loop.summary.all.held", "loop.summary.all.trials"), held_of),
    (Cell(3), "loop.summary.outcomes.refused", "{}"),
    (Cell(4), Derived("trials not held that ran", lambda d: d["loop"]["summary"]["all"]["ran"]
                      - d["loop"]["summary"]["all"]["held"]), "{}"))
add(RESULTS_MD, "Of the 39 objects that ran, 36 were held", "generality.json",
    ("39 objects", "loop.summary.all.ran", "{} objects"),
    ("36 were held (92%)", ("loop.summary.all.held", "loop.summary.all.held_of_ran"),
     lambda v: f"{v[0]} were held ({percent(v[1])})"))
add(RESULTS_MD, "0.31 mm / 0.33°.", "generality.json",
    ("0.31 mm / 0.33°", ("loop.summary.all.pose_error_mm", "loop.summary.all.pose_error_deg"),
     "{:.2f} mm / {:.2f}°"))
add(RESULTS_MD, "The median real-time factor was 0.24 (0.10 in the run before", "generality.json",
    ("0.24", "loop.summary.all.real_time_factor", "{:.2f}"))
add(RESULTS_MD, "a median 0.37 s; the families' median, 0.93 s, is 2.53× that.", "generality.json",
    ("0.37 s", "library.median_seconds", "{:.2f} s"),
    ("2.53×", "library.families_median_ratio", "{:.2f}×"))
add(RESULTS_MD, "tilts past 90° within 3 s", "generality.json",
    ("90°", "loop.standing_tilt_deg.superellipsoid_3", "{:.0f}°"))
add(RESULTS_MD, "Every other object of the 40 stands alone within 0.02°.", "generality.json",
    ("0.02°", Derived("the largest tilt alone of the objects but superellipsoid 3",
                      lambda d: max(v for k, v in d["loop"]["standing_tilt_deg"].items()
                                    if k != "superellipsoid_3")), "{:.2f}°"))
add(RESULTS_MD, "- **Time, 0.93 s median against 1 s.**", "generality.json",
    ("0.93 s", "targets[1].measured", "{}"))
add(README, "98 of 100 get a feasible target", GEN16,
    ("98 of 100", Derived("objects with a feasible target, of all", lambda d: (
        sum(f["feasible"] for f in d["families"].values()), len(d["objects"]))),
     "{} of {}"),
    ("11 of them", Derived("objects whose every target was found hand first",
                           lambda d: sum(f["hand_first"] for f in d["families"].values())),
     "{} of them"))
add(README, "by closing the hand on the object where the planner's contacts gave none, and",
    GEN16, ("37 of 40", ("loop.summary.all.held", "loop.summary.all.trials"), "{} of {}"))
add(README, "are held in the closed loop, 37 of the 39", GEN16,
    ("37 of the 39", ("loop.summary.all.held", "loop.summary.all.ran"), "{} of the {}"))
add(README, "Planning and targets take a median 1.43 s per object", GEN16,
    ("1.43 s", "targets[1].measured", "{}"))
add(README, "1.74× the library objects' median", GEN16,
    ("1.74×", "library.families_median_ratio", "{:.2f}×"))
add(README, "since style 2's wraps, 0.93 s before them", "generality.json",
    ("0.93 s", "targets[1].measured", "{}"))
add(README, "it held 9/10 with label masks and 10/10", "grasp_bottle.json",
    ("9/10", ("summary.objects_against[estimator.segmentation].bottle.label.held",
              "summary.objects_against[estimator.segmentation].bottle.label.trials"), held_of),
    ("10/10", ("summary.objects_against[estimator.segmentation].bottle.color.held",
               "summary.objects_against[estimator.segmentation].bottle.color.trials"), held_of))
def group_cells(g, held=2, rate=3, error=4, rtf=5):
    """The figures of a sweep group's table row `g` (a key path): held of trials, the rate
    and its Wilson interval, the median pose error (mm / °), the median real-time factor,
    in those columns (None leaves one out)."""
    cells = [(Cell(held), (f"{g}.held", f"{g}.trials"), held_of),
             (Cell(error, 0), f"{g}.pose_error_mm", "{:.2f} mm"),
             (Cell(error, 1), f"{g}.pose_error_deg", "{:.2f}°"),
             (Cell(rtf), f"{g}.real_time_factor", "{:.2f}")]
    if rate is not None:
        cells.append((Cell(rate), (f"{g}.rate", f"{g}.interval_95"), rate_wilson))
    return cells


#: The style-2 sweep's held of trials per object, "10/10, 9/10, 10/10".
STYLE2_HELD = Derived("held of trials per object", lambda d: ", ".join(
    f"{d['summary']['objects'][n]['held']}/{d['summary']['objects'][n]['trials']}"
    for n in ("cylinder", "bottle", "box")))
BOTTLE = "| bottle, masks | held | rate [Wilson 95%] |"
for label, mask in (("as its convex pieces, label", "label"),
                    ("as its convex pieces, colour", "color")):
    add(RESULTS_MD, Row(BOTTLE, label), "grasp_bottle.json", *group_cells(
        f"summary.objects_against[estimator.segmentation].bottle.{mask}"))
LIBRARY_LABEL = "| object, label masks | held | median pose error at the grasp |"
for name in ("cylinder", "box", "sphere", "disk", "bottle", "cup", "all"):
    g = "summary.all" if name == "all" else f"summary.objects.{name}"
    add(RESULTS_MD, Row(LIBRARY_LABEL, name), "grasp_label.json",
        *group_cells(g, rate=None, error=3, rtf=4))
add(README, "The six library objects were held 60/60", "grasp_label.json",
    ("60/60", ("summary.all.held", "summary.all.trials"), held_of))
add(README, "bottle and the box were held 10/10, 9/10 and 10/10", "grasp_style2.json",
    ("10/10, 9/10 and 10/10", STYLE2_HELD, lambda v: " and ".join(v.rsplit(", ", 1))))
add(README, "six library objects were held 60/60 with label masks, the box by style 2",
    "grasp_styles.json", ("60/60", ("summary.all.held", "summary.all.trials"), held_of),
    ("style 2", Derived("the style the box's trials took", lambda d: next(
        k.split(", ")[1] for k in d["summary"]["styles"] if k.startswith("box, "))), "{}"))
README_STYLES = "| object, label masks | style 2 only: held |"
for name in ("cylinder", "box", "sphere", "disk", "bottle", "cup"):
    g = f"summary.objects.{name}"
    add(README, Row(README_STYLES, name), "grasp_styles.json",
        (Cell(3), Derived(f"the styles the {name}'s trials took", lambda d, n=name: ", ".join(
            k.split("style ")[1] for k in d["summary"]["styles"] if k.startswith(f"{n}, "))),
         "{}"),
        (Cell(4), (f"{g}.held", f"{g}.trials"), held_of))
    if name in ("cylinder", "box", "bottle"):
        add(README, Row(README_STYLES, name), "grasp_style2.json",
            (Cell(2), (f"{g}.held", f"{g}.trials"), held_of))
STYLE2 = "| object, `styles: [2]` | held | rate [Wilson 95%] |"
for name in ("cylinder", "bottle", "box"):
    add(RESULTS_MD, Row(STYLE2, name), "grasp_style2.json",
        *group_cells(f"summary.objects.{name}"))
ALL_STYLES = "| object, all styles | style chosen | held |"
for name in ("cylinder", "box", "sphere", "disk", "bottle", "cup", "all"):
    g = "summary.all" if name == "all" else f"summary.objects.{name}"
    figures = group_cells(g, held=3, rate=None)
    if name != "all":
        figures.append((Cell(2), Derived(f"the styles the {name}'s trials took", lambda d, n=name:
                        ", ".join(k.split("style ")[1] for k in d["summary"]["styles"]
                                  if k.startswith(f"{n}, "))), "{}"))
    add(RESULTS_MD, Row(ALL_STYLES, name), "grasp_styles.json", *figures)
TARGETS_16 = "| target (issue 16) | goal | measured | |"
add(RESULTS_MD, Row(TARGETS_16, "style 2 held"), "grasp_style2.json",
    (Cell(3), STYLE2_HELD, "{}"))
add(RESULTS_MD, Row(TARGETS_16, "every library object"), "grasp_styles.json",
    (Cell(3), ("summary.all.held", "summary.all.trials"), held_of))
add(RESULTS_MD, Row(TARGETS_16, "a style-2 grasp held"), "grasp_style2.json",
    (Cell(3), ("summary.all.held", "summary.all.trials"), "{} of {}"))
PLANNING_16 = "| family (issue 16) | objects with a feasible target |"
LOOP_16 = "| family (issue 16) | held | not held, why |"
for family in ("superellipsoid", "revolution", "box", "extrusion"):
    add(RESULTS_MD, Row(PLANNING_16, family), GEN16, *family_cells(family))
    add(RESULTS_MD, Row(LOOP_16, family), GEN16,
        (Cell(2), (f"loop.families.{family}.held", f"loop.families.{family}.trials"),
         held_of))
add(RESULTS_MD, Row(LOOP_16, "all"), GEN16,
    (Cell(2), ("loop.summary.all.held", "loop.summary.all.trials"), held_of))
for k, label in enumerate(("objects with a feasible target", "planning + targets",
                           "deepest kept target", "held in the closed loop")):
    add(RESULTS_MD, Row("| target (issue 15), again | goal | measured | |", label), GEN16,
        (Cell(2), f"targets[{k}].goal", lambda g: minus(goal(g))),
        (Cell(3), f"targets[{k}].measured", minus),
        (Cell(4), f"targets[{k}].met", verdict))
add(RESULTS_MD, "- **Time, missed.** The median rose from 0.93 s to 1.43 s", GEN16,
    ("1.43 s", "targets[1].measured", "{}"))
add(RESULTS_MD, "from 0.37 s to 0.82 s in the same run (the families at 1.74× it", GEN16,
    ("0.82 s", "library.median_seconds", "{:.2f} s"),
    ("1.74×", "library.families_median_ratio", "{:.2f}×"))
add(RESULTS_MD, "- **Held.** 37 of 40 (36 before)", GEN16,
    ("37 of 40", ("loop.summary.all.held", "loop.summary.all.trials"), "{} of {}"))
add(RESULTS_MD, "itself (alone in the plant it tilts 90° within 3 s, as before)", GEN16,
    ("90°", "loop.standing_tilt_deg.superellipsoid_3", "{:.0f}°"))
add(RESULTS_MD, "- **Styles.** 41 of the 50 boxes and extrusions have a style-2 target", GEN16,
    ("41 of the 50", Derived("boxes and extrusions with a style-2 target", lambda d: sum(
        d["families"][f]["styles"].get("2", 0) for f in ("box", "extrusion"))),
     "{} of the 50"))
GENERALITY_TARGETS = "| target (issue 15) | goal | measured | |"
for k, label in enumerate(("objects with a feasible target", "planning + targets",
                           "deepest kept target", "held in the closed loop")):
    add(RESULTS_MD, Row(GENERALITY_TARGETS, label), "generality.json",
        (Cell(2), f"targets[{k}].goal", lambda g: minus(goal(g))),
        (Cell(3), f"targets[{k}].measured", minus),
        (Cell(4), f"targets[{k}].met", verdict))

# ---------------------------------------------------------------- the field's protocol (issue 17)
ROBUST = "robust.json"
ROBUST_TABLES = {"robust": "| object, robust protocol, the palm first | held (hold test passed) |",
                 "robust_nearest": "| object, robust protocol | held (hold test passed) |"}
for sweep, header in ROBUST_TABLES.items():
    for name in OBJECTS + ("all",):
        g = f"groups.{sweep}.all" if name == "all" else f"groups.{sweep}.objects.{name}"
        s = f"summaries.{sweep}.all" if name == "all" else f"summaries.{sweep}.objects.{name}"
        add(RESULTS_MD, Row(header, name), ROBUST,
            (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
            (Cell(4, 0), f"{s}.pose_error_mm", "{:.2f} mm"),
            (Cell(4, 1), f"{s}.pose_error_deg", "{:.2f}°"),
            (Cell(5), f"{g}.grasp_time_s.median", "{:.1f} s"))
RIG_TABLE = "| hand, rig 5 mm / 1° off | held |"
for name in ("estimated", "measured"):
    g = f"groups.rig_error.{name}"
    add(RESULTS_MD, Row(RIG_TABLE, name), ROBUST,
        (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
        (Cell(5), f"summaries.rig_error.variables.hand_pose.{name}.real_time_factor",
         "{:.2f}"))
LAW_TABLE = "| finger law | held |"
for name in ("preshape", "paper"):
    g = f"groups.finger_law.{name}"
    add(RESULTS_MD, Row(LAW_TABLE, name), ROBUST,
        (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
        (Cell(4), f"{g}.grasp_time_s.median", "{:.2f} s"),
        (Cell(5), f"{g}.peak_hand_force_n.median", "{:.1f} N"),
        (Cell(6), f"{g}.touched_before_grasp", "{}"),
        (Cell(7), f"{g}.hand_force_before_grasp_n.median", "{:.2f} N"))


def robust_held(quote, group):
    """A quoted "held of trials" of a group of robust.json, as "{} of {}"."""
    return (quote, (f"groups.{group}.held", f"groups.{group}.trials"), "{} of {}")


add(README, "Taking the nearest target of any style (seeds 200-219),", ROBUST,
    robust_held("85 of 120", "robust_nearest.all"))
add(README, "at 20 new places (seeds 220-239), **", ROBUST,
    robust_held("106 of 120", "robust.all"))
add(README, "held: the target, 95%, is missed**, by the thin disk (", ROBUST,
    robust_held("10 of 20", "robust.objects.disk"))
add(README, "the bottle's fingertip grasps held", ROBUST,
    robust_held("0 of 20", "robust_nearest.objects.bottle"))
add(README, "  palm's 18 of 20).", ROBUST,
    robust_held("18 of 20", "robust.objects.bottle"))
add(README, "hand held 18/18 and the measured hand 7/18", ROBUST,
    ("18/18", ("groups.rig_error.estimated.held", "groups.rig_error.estimated.trials"), held_of),
    ("7/18", ("groups.rig_error.measured.held", "groups.rig_error.measured.trials"), held_of))
add(README, "held 12/18 against the", ROBUST,
    ("12/18", ("groups.finger_law.paper.held", "groups.finger_law.paper.trials"), held_of))
add(README, "pre-shape law's 18/18 at the same places", ROBUST,
    ("18/18", ("groups.finger_law.preshape.held", "groups.finger_law.preshape.trials"), held_of))
add(RESULTS_MD, "force 0 for both; the largest push was the paper law's", ROBUST,
    ("18.0 N", "groups.finger_law.paper.hand_force_before_grasp_n.max", "{:.1f} N"),
    ("2.3 N", "groups.finger_law.preshape.hand_force_before_grasp_n.max", "{:.1f} N"))
add(RESULTS_MD, "**Held with the hold test passed, the nearest target:", ROBUST,
    robust_held("85 of 120", "robust_nearest.all"))
add(RESULTS_MD, "**Held with the hold test passed, the palm first:", ROBUST,
    robust_held("106 of 120", "robust.all"))
add(RESULTS_MD, "the side). The hand touched the object before the grasp latched in", ROBUST,
    ("43 of the 120", ("groups.robust.all.touched_before_grasp", "groups.robust.all.trials"),
     "{} of the {}"))
add(RESULTS_MD, "(55 with the nearest target): every sphere and cup", ROBUST,
    ("55 with", "groups.robust_nearest.all.touched_before_grasp", "{} with"))
add(RESULTS_MD, "bottles, and no cylinder or box. The median real-time factor", ROBUST,
    ("0.19", "summaries.robust.all.real_time_factor", "{:.2f}"))
add(RESULTS_MD, "with the first run's 0.26", ROBUST,
    ("0.26", "summaries.robust_nearest.all.real_time_factor", "{:.2f}"))
add(RESULTS_MD, "pose error the grasp is placed with (median", ROBUST,
    ("1.28 mm", "summaries.robust.objects.disk.pose_error_mm", "{:.2f} mm"))
PALM_TRIALS = "robust/robust/trials.jsonl"
PALM_EASY = "grasp_palm_first.json"


def _overrides(records, obj, held, name):
    return [r["config"]["overrides"][name] for r in records
            if r["object"] == obj and (r["outcome"] == "held") == held]


def _span(values):
    return f"{min(values):.2f}-{max(values):.2f}"


def _disk_medians(name):
    """The median override ``name`` of the disks lost, then of those held."""
    return Derived(f"the median {name} of the disks lost and held",
                   lambda d: [float(statistics.median(_overrides(d, "disk", held, name)))
                              for held in (False, True)])


add(RESULTS_MD, "Without the disk,", PALM_TRIALS,
    ("96 of the other 100", Derived("held and trials of every object but the disk",
                                    lambda d: (sum(r["outcome"] == "held" for r in d
                                                   if r["object"] != "disk"),
                                               sum(r["object"] != "disk" for r in d))),
     lambda v: f"{v[0]} of the other {v[1]}"))
add(RESULTS_MD, "0.11-0.39 kg, friction 0.56-0.95", PALM_TRIALS,
    ("0.11-0.39 kg", Derived("the held disks' mass range",
                             lambda d: _span(_overrides(d, "disk", True, "object.mass"))),
     "{} kg"),
    ("0.56-0.95", Derived("the held disks' friction range",
                          lambda d: _span(_overrides(d, "disk", True, "object.friction"))),
     "{}"),
    ("median 0.51 kg against 0.25", _disk_medians("object.mass"),
     lambda v: f"median {v[0]:.2f} kg against {v[1]:.2f}"))
add(RESULTS_MD, "and slicker (median friction", PALM_TRIALS,
    ("0.43 against 0.75", _disk_medians("object.friction"),
     lambda v: f"{v[0]:.2f} against {v[1]:.2f}"))
add(RESULTS_MD, "bottle it closed on, the heaviest (", PALM_TRIALS,
    ("5 of them at 0.5 kg", Derived("the held bottles of 0.5 kg or more",
                                   lambda d: sum(m >= 0.5 for m in _overrides(
                                       d, "bottle", True, "object.mass"))),
     "{} of them at 0.5 kg"))
add(RESULTS_MD, "most 1.0° and slipping at most 0.7 mm in the test", PALM_TRIALS,
    ("1.0°", Derived("the held bottles' largest turn in the test",
                     lambda d: max(math.degrees(r["hold_test"]["worst_turn_rad"]) for r in d
                                   if r["object"] == "bottle" and r["outcome"] == "held")),
     "{:.1f}°"),
    ("0.7 mm", Derived("the held bottles' largest slip in the test",
                       lambda d: max(1e3 * r["hold_test"]["worst_slip_m"] for r in d
                                     if r["object"] == "bottle" and r["outcome"] == "held")),
     "{:.1f} mm"))
add(RESULTS_MD, "approach, 1.5 s in, with", PALM_TRIALS,     # record 90: the bottle at seed 230
    ("1.5 s in", "[90].first_touch_s", "{:.1f} s in"))
add(RESULTS_MD, "approach, 1.5 s in, with", PALM_TRIALS,
    ("187 N and 106 N", Derived("the lost bottles' push before the grasp",
                                lambda d: sorted((r["hand_force_before_grasp_n"] for r in d
                                                  if r["object"] == "bottle"
                                                  and r["outcome"] != "held"), reverse=True)),
     lambda v: f"{v[0]:.0f} N and {v[1]:.0f} N"))
add(RESULTS_MD, "(17 of 20 with its rings), the", PALM_TRIALS,
    ("the 5 draws of 0.5 kg", Derived("the cylinders of 0.5 kg or more",
                                      lambda d: sum(r["config"]["overrides"]["object.mass"]
                                                    >= 0.5 for r in d
                                                    if r["object"] == "cylinder")),
     "the {} draws of 0.5 kg"))
README_ROBUST = "| object | easy protocol, the nearest target: held |"
for name in OBJECTS + ("all",):
    e = "summary.all" if name == "all" else f"summary.objects.{name}"
    add(README, Row(README_ROBUST, name), "grasp_styles.json",
        (Cell(2), (f"{e}.held", f"{e}.trials"), held_of))
    add(README, Row(README_ROBUST, name), PALM_EASY,
        (Cell(3), (f"{e}.held", f"{e}.trials"), held_of))
    for col, sweep in ((4, "robust_nearest"), (5, "robust")):
        g = f"groups.{sweep}.all" if name == "all" else f"groups.{sweep}.objects.{name}"
        add(README, Row(README_ROBUST, name), ROBUST,
            (Cell(col), (f"{g}.held", f"{g}.trials"), held_of))
add(RESULTS_MD, "grasps cost time: the median real-time factor was", PALM_EASY,
    ("0.44", "summary.all.real_time_factor", "{:.2f}"))
add(RESULTS_MD, "two trials at a time): held 59 of 60", PALM_EASY,
    ("59 of 60", ("summary.all.held", "summary.all.trials"), "{} of {}"))
add(RESULTS_MD, "the median real-time factor was 0.44, against", "grasp_styles.json",
    ("0.54", "summary.all.real_time_factor", "{:.2f}"))
add(README, "nearest target taken and again with the palm first (", PALM_EASY,
    ("59 of 60", ("summary.all.held", "summary.all.trials"), "{} of {}"))

# ================================================================ not checked
# Quoted, but no current results file holds them (doc, quoted text, why):
# docs/results.md  issue 17's prose: "15-27°", "0.43-0.60 kg", "5.1-5.3°", "13 mm", "0.55-0.60
#                  kg", "179°", "0.44 kg against 0.28 kg", "0.65 against 0.68", "6 of them",
#                  "in the +x direction", the cause counts by object, "55 of the trials"
#                  (medians and counts over robust/robust_nearest/trials.jsonl, read by a
#                  script); "0.87 s", "82%", "91%" (the law's arithmetic); "about 10 mm"
#                  (1° at 0.6 m)
# docs/results.md  the palm first's prose: "0.3° and 0.2°" (two re-runs of the first
#                  run's bottles with style 2, printed); "86° and 109°", "0.1-0.2 s",
#                  "0.58-0.59 kg" (the sphere's lost trials in
#                  robust/robust/trials.jsonl, read by a script); "2.7 s and 2.6 s" (the
#                  nearest run's table); the disk's replay ("10.0 mm", "10.0-10.2 mm",
#                  "9.0-9.9 mm", "5-11 N", "0.5-2.8 N", "7.6 N", "5.4 N": Drake's contact
#                  results printed by a script, once); the rig error's "18/18 and 8/18"
#                  with the nearest target (robust.json's git history, commit 48927cd)
# README.md        issue 17's "within half a millimetre", "about 10 mm" (the rig table's
#                  medians, rounded)
# README.md        "15 Hz", "30 s runs", "the 2 cores", "8 cm (80% of the lift)", "1 cm",
#                  "2 s hold" (closed-loop prose)  settings (the sweep file, the scenario's
#                                                  defaults, the machine), not results
# README.md        "0.4° / 5 mm" (results prose)   the paper's figure (paper.md, fig. 8)
# README.md        "11.0–12.9×"                    other runs: cga.json's git history
# README.md        "0.36° / 0.75 mm" (pose table, label and noisy colour rows)
#                                                  max over the estimates found: not stored
# README.md        "0.4° / 5 mm" (pose table)      the paper's figure
# docs/results.md  "47 µs and 210 µs"              other runs, not committed
# docs/results.md  "86–104 ns/point"               other runs, not committed
# docs/results.md  "7.4–10.0 µs"                   other runs, not committed
# docs/results.md  "10.7×–12.9×"                   cga.json's git history
# docs/results.md  "95.7 ns/point", "1.1×"         a run on a loaded machine, not committed
# docs/results.md  "12.2 µs"                       cga.json's git history (9c37d03)
# docs/results.md  "about 1 µs"                    an estimate, not measured
# docs/results.md  "max 2e-16 m" (hand accuracy)   a test figure (tests/hand/)
# docs/results.md  "30.4–32.5 µs", "0.216–0.231 µs", "5.59–5.76 µs", "20×–27×"
#                                                  other runs: hand.json's git history
# docs/results.md  "185 µs before the review"      hand.json's git history (2a0175a)
# docs/results.md  "0.082", "gains two"            grasp_planning.json before the rings
# docs/results.md  "166 ms before the rings"       grasp_planning.json's git history
# docs/results.md  "161–197 ms"                    earlier runs, not committed
# docs/results.md  "0.8 s" (Dex-Net)               a published figure (field-anchors.md)
# docs/results.md  "about a third"                 a profile, not in the JSON
# docs/results.md  "0.90 s"                        a run of the older code, not committed
# docs/results.md  "about 8 minutes"               pose.json stores no wall time
# docs/results.md  "within 0.4° and 5 mm", "0.4°", "5 mm" (pose table)
#                                                  the paper's figure
# docs/results.md  "0.21°" (box without pose 24)   pose.json's git history (f5bea5d)
# docs/results.md  "0.36° over the estimates found", "0.75 mm found", "0.36° found"
#                                                  max over the estimates found: not stored
# docs/results.md  "49 to 26", "0.64° to 0.29°"   a diagnostic of one pose
# docs/results.md  "0.27 px"                       a diagnostic of one pose
# docs/results.md  "135 ms", "210 ms" (before the review)
#                                                  pose.json's git history (f5bea5d)
# docs/results.md  "a median of 9 mm"              an earlier run, before the lights
# docs/results.md  "5.4° and 9 mm off"             an earlier run (the review's finding)
# docs/results.md  "x ±6 cm, y 10–20 cm", "15 Hz", "30 s", "8 cm of the 10 cm", "1 cm",
#                  "0.1 s", "2 s" (issue 7)        settings (the sweep file, the scenario's
#                                                  defaults), not results
# docs/results.md  "60/60", "0.75", "0.43" (2026-12-13)
#                                                  grasp_label.json, grasp_color.json: removed
#                                                  (their git history)
# docs/results.md  "7.8 s simulated in 17.0 s", "5.9 s", "4.7 s", "3.0 s", "26 ms per tick"
#                                                  a profile, not in the JSON
# docs/results.md  "40 of 60 each (67%)", "19 s"   the run before the session's changes
# docs/results.md  "8 cm", "95% 11 mm", "10 mm disk", "20 mm up", "1.5–1.9 mm", "10 ms
#                  tick", "50 mm", "±90°" (issue 7) diagnostics and geometry, not results
# docs/results.md  issue 12's figures: "60/60", "0.23 / 1.06 mm", "2e-13 mm", "0.18 mm",
#                  "56", "2e-12 m", "8e-16", "1e-12", "0.63 / 0.38", "0.58 / 0.42",
#                  "7.24 s", "7.36 s"; the pebble's "9.8 cm", "0.39 mm / 0.56°", "8.0 s
#                  simulated in 60 s", "0.13"      before/after and one-off runs, not committed
# docs/results.md  "15 MiB", "316 → 391 MiB"       the run before the fix
# docs/results.md  "45 MiB"                        a test figure (tests/test_memory.py)
# docs/results.md  "0.34", "0.15", "0.07", "0.18" (generality's real-time factor by family)
#                                                  medians over generality/trials.jsonl
# docs/results.md  "4.9 mm inside the neck", "12 mm inside the cylinder and the bottle"
#                                                  reasons of grasp_planning.json's git
#                                                  history: the targets exist now (issue 16)
# docs/results.md  "0.015 rad", "1.17 rad", "7.4e-4 rad", "0.013 rad", "0.025 rad",
#                  "2.58 s", "0.66 rad against 0.53", "9 on the box", "16–71 N over 0.3 s",
#                  "1.3 s in" (issue 16)           test figures and diagnostics of one run
# docs/results.md  "1.42 rad", "1.08 rad", "0.2 kg", "13 mm", "1.58 rad", "0.71 rad"
#                                                  (issue 16) a replay of one trial
# docs/results.md  "26 N and 21 N", "5–7 N", "10–13 N", "(1.00, 0.01, 0.00)" (issue 16)
#                                                  contact results of one run, not stored
# docs/results.md  "60/60 too (not committed)" (issue 16)
#                                                  the run before the style-2 targets
# docs/results.md  "14–86% larger", "17.8 mm", "9 pieces" diagnostics of an earlier
#                                                  generality run
# docs/results.md  "52/100", "19/40" (generality's first run), "2.4 mm inside a ridge",
#                  "8-17 mm apart", "54% of a profiled box's catalogue", "0.1 mm",
#                  "1.1 mm less", "0.06 mm" (the sampled distance), "12 mm proud", the
#                  reasons' "27-36 mm", "16.5 mm", "2.4 mm", "24.8 mm", "43-64 mm",
#                  "1.2 mm" (generality.json's reasons, free text), the disk's "0.32 mm",
#                  "1.5 mm", "0.17 mm" and the sphere's "0.5 mm"
#                                                  diagnostics, a profile, test figures
#                                                  (tests/objects/test_distance.py) and
#                                                  the reasons' prose
# docs/results.md  "83/100", "28/40", "5.47 s", "−2.79 mm", "0.18" (generality's run of
#                  2026-12-16), "10.86, 12.11, 6.34 and 4.29 s", "226 ms" (grasp_planning's
#                  run of 2026-12-16)                 their git history
# docs/results.md  "282 ms", "272 ms" (the planner timed back to back), "3.2 s", "1.45 s",
#                  "2.5 s" (a profile of superellipsoid_4), revolution 20's "1.5 mm" and
#                  "0.5 mm", "84 × 54 × 46 mm", "e1 = 0.31", the reasons' "5.7 mm" and
#                  "3.2 mm", "20-26 s", "4×", "5e-16", "3e-9"
#                                                  one-off timings, diagnostics and the
#                                                  reasons' prose, not in the results files
# docs/results.md  generality's evening run: "97/100", "35/40", "2.24 s", "−0.60 mm",
#                  "0.09" (the run of d2ceb83), "0.05", "0.10", "0.11", "0.19" (the real-
#                  time factor by family: medians over generality/trials.jsonl), "1.02 s"
#                  and "1.43×" (a run stopped in its loop), "0.71×", "0.75×", "17 objects",
#                  "about 1.6 s" (a one-off interleaved timing), "0.344 px", "0.65°, 0.79
#                  mm", "22 contour samples", "1.0 px", "0.35 px", "1.6 px", "17 wedges",
#                  "4.4 s", "1-2 s", "2%", "19%" (diagnostics of extrusions 3 and 4),
#                  "6.0 mm and 1.7°" (the sphere's target moved), "95°", "90°", "0.013",
#                  "0.04-0.05", "25 minutes", "46 × 29 × 152 mm", "8 evaluations", "2-3 µs",
#                  "0.8-1.3 s", "0.1-0.2 s", "17-18 s", README's "6 mm", the re-runs'
#                  "9.8 cm", "0.0 mm", "8.0 s", "571 and 597 s", "0.01", "2-4×"; the
#                  library run's "0.55 overall on 2026-12-16" (its git history); README's
#                  "678 tests in about 2½ min", "716 tests", "7 min 10 s", "7 min 56 s"
#                                                  test-suite timings, not results files
#                                                  diagnostics, one-off timings and the
#                                                  trial records' prose
# docs/results.md  generality's run of 7c4652d: "0.14", "0.22", "0.43", "0.32" (the real-
#                  time factor by family: medians over generality/trials.jsonl), "0.10"
#                  (the run before), "101°", "91°" (the trial records' prose), "e1 = 0.87",
#                  "t = 1 s" (superellipsoid 162, a diagnostic run), "3.7 mm" (the
#                  reasons' prose), "10 mm" (revolution 191), "0.5 mm and 2.6 mm" (the
#                  meshes' depth inside their hulls), "22 ms", "4 ms", "24 of its 58 s",
#                  "21.8 s against 36.8 s", "41.6 s against 51.6 s" (one-off timings),
#                  "1.77 s", "1.02 s" (other runs), "54%", "24%", "1.4 µs", "4.5%", "158 of
#                  the 5939", "0.957×", "48 objects" (a profile and an interleaved timing),
#                  "4514", "7.8 s", "1000", "25-200 µm", "0.32 mm", "1.0 s", "25.1 s" (the
#                  collision hull not kept), "7%"; README's "2.53×" is checked
#                                                  diagnostics and one-off timings
# docs/results.md  "2 MiB a run"                   a diagnostic of the start check
# docs/results.md  "1.86× and 1.62×" (sweeps)     sweep.json's git history (46fd93f: ratio
#                                                  2.06 and 1.80 over 1.11 for 1 worker)
# docs/results.md  "104 trials", "(104 already in", "the other 100"
#                                                  the interrupted run: the records do not say
#                                                  which run wrote them
# docs/results.md  "10.5 and 15 min"               the two runs' wall times: not stored

# ---------------------------------------------------------------- the servo (issue 18)
SERVO = "servo.json"
MOVES_TABLE = "| target, servo | held | touched before the grasp (not by a fingertip) |"
for label, sweep in (("palm first", "servo_moves"), ("nearest", "servo_moves_nearest")):
    for planner in ("horizon", "straight"):
        g = f"groups.{sweep}.{planner}"
        add(RESULTS_MD, Row(MOVES_TABLE, f"{label}, {planner}"), SERVO,
            (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
            (Cell(3), f"{g}.touched_before_grasp", "{}"),
            (Cell(4), f"{g}.hand_force_before_grasp_n_max", "{:.1f} N"),
            (Cell(5), f"{g}.grasp_time_s_median", "{:.2f} s"))
CONVEYOR_TABLE = "| prediction | held | median / longest time to the grasp |"
for label, key in (("on", "True"), ("off", "False")):
    g = f"groups.servo_conveyor.{key}"
    add(RESULTS_MD, Row(CONVEYOR_TABLE, label), SERVO,
        (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
        (Cell(3), (f"{g}.grasp_time_s_median", f"{g}.grasp_time_s_max"), "{:.2f} / {:.2f} s"),
        (Cell(4), f"{g}.pose_error_mm_median", "{:.2f} mm"),
        (Cell(5), f"{g}.real_time_factor_median", "{:.2f}"))
STANDARD_TABLE = "| servo | held | touched before the grasp (not by a fingertip) |"
for planner in ("horizon", "straight"):
    g = f"groups.servo_standard.{planner}"
    add(RESULTS_MD, Row(STANDARD_TABLE, planner), SERVO,
        (Cell(2), (f"{g}.held", f"{g}.trials"), held_of),
        (Cell(3), f"{g}.touched_before_grasp", "{}"),
        (Cell(4), f"{g}.hand_force_before_grasp_n_max", "{:.1f} N"),
        (Cell(5), f"{g}.grasp_time_s_median", "{:.2f} s"),
        (Cell(6), f"{g}.real_time_factor_median", "{:.2f}"))
SOLVE_TABLE = "| solve (every control period before the latch, OSQP) | measured | target |"
add(RESULTS_MD, Row(SOLVE_TABLE, "median (ms"), SERVO,
    (Cell(2), "targets[what=solve: median (ms)].measured", "{}"))
add(RESULTS_MD, Row(SOLVE_TABLE, "p95 (ms"), SERVO,
    (Cell(2), "targets[what=solve: p95 (ms, the trials' median; worst trial beside)].measured",
     lambda v: v.split()[0]))
add(RESULTS_MD, Row(SOLVE_TABLE, "p95 of the worst"), SERVO,
    (Cell(2), "targets[what=solve: p95 (ms, the trials' median; worst trial beside)].measured",
     lambda v: v.split()[1].strip("()")))
add(RESULTS_MD, Row(SOLVE_TABLE, "failed solves"), SERVO,
    (Cell(2), Derived("the failed solves and all the solves of the horizon's groups",
                      lambda d: [sum(g[k] for s in d["groups"].values()
                                     for name, g in s.items() if name != "straight")
                                 for k in ("failed_solves", "solves")]),
     lambda v: f"{v[0]} of {v[1]:,}"))
add(RESULTS_MD, "**Held no worse: met (60/60 against 59/60). The real-time factor", SERVO,
    ("0.95×", "targets[what=easy protocol: real-time factor, horizon / straight (medians)]"
     ".measured", "{}×"))
add(README, "10/10 with nothing but the fingertips touching it before the grasp, and 10/10",
    SERVO,
    ("10/10 with nothing", "groups.servo_moves.horizon.held", "{}/10 with nothing"),
    ("and 10/10", "groups.servo_moves_nearest.horizon.held", "and {}/10"))
add(README, "reach); on a conveyor at 3 cm/s it was held 10/10 with the prediction", SERVO,
    ("10/10 with the prediction", "groups.servo_conveyor.True.held", "{}/10 with the prediction"))
add(README, "the grasp 0.84 mm (10/10 without,", SERVO,
    ("0.84 mm", "groups.servo_conveyor.True.pose_error_mm_median", "{:.2f} mm"),
    ("1.97 mm behind", "groups.servo_conveyor.False.pose_error_mm_median", "{:.2f} mm behind"),
    ("17.6 s late", "groups.servo_conveyor.False.grasp_time_s_max", "{:.1f} s late"))
add(README, "servo's tick (its rows and its solve) took a median 2.67 ms", SERVO,
    ("2.67 ms", "targets[what=solve: median (ms)].measured", "{} ms"),
    ("p95 6.56 ms", "targets[what=solve: p95 (ms, the trials' median; worst trial beside)]"
     ".measured", lambda v: f"p95 {v.split()[0]} ms"))
add(README, "3 and 10 ms met). On the easy protocol", SERVO,
    ("60/60", ("groups.servo_standard.horizon.held", "groups.servo_standard.horizon.trials"),
     "{}/{}"),
    ("59/60", ("groups.servo_standard.straight.held", "groups.servo_standard.straight.trials"),
     "{}/{}"))
add(README, "(the bottle at seed 3 struck on the approach), at 0.95× its real-time", SERVO,
    ("0.95×", "targets[what=easy protocol: real-time factor, horizon / straight (medians)]"
     ".measured", "{}×"))
# Not checked here (issue 18): docs/results.md's "1.53 s", "10 ms later", "111 N" (the
# trial records' prose, servo/servo_moves_nearest/trials.jsonl), "2 mm behind" (3 cm/s over
# a frame), "17.1-17.8 s" (servo/servo_conveyor/trials.jsonl), "79 N" (the straight arm's
# record, servo/servo_standard/trials.jsonl), "0.73 mm", "12.9 mm" and "12.5 mm" (the palm
# carried in the close and the guess shifted, tried and not kept: a conveyor run and
# test runs of dbfa575), "0.21" and "0.20" (one-off runs of the
# default scenario at one hour), "0.44" (grasp_palm_first.json, checked where README
# quotes it), "3.3 against 3.5 ms" (a one-off sequence), "1,912 points", "a tenth of a
# millisecond" (one-off timings); the config's values (5 mm, 3 m/s², 20 rad/s², ten
# periods, 8 guarded rows, 100 unknowns, ρ = 100, λ = 300); README's test count and time
# (test-suite timings); "449 solves", "1.67 s of the run's 33.3 s" (one cProfile run),
# "0.99×" of 892e7e1's run (the history of servo.json), "about 0.7 ms a tick" (the moves'
# medians before and after, servo/servo_moves/trials.jsonl against its history), the
# hand frames' "775-825 µs" and the rest (one-off timings), "1.5 mm" and "0.3 mm" (the
# slack price's test case, run by hand).


# ---------------------------------------------------------------- speed (issue 20)
PROFILE_TABLE = "| wall s per simulated s | label, before | label, after |"
ROWS_20 = (("rendering: colour images", ("rendering: colour images",)),
           ("rendering: label images", ("rendering: label images",)),
           ("object estimator", ("object estimator (segmentation, fit)",)),
           ("hand estimator", ("hand estimator",)),
           ("sequencer and horizon servo", ("sequencer and horizon servo",)),
           ("target lookup", ("target lookup (ε, the choice)",)),
           ("finger controller", ("finger controller (eq. 59, eq. 40)",)),
           ("motion filter, contact record", ("motion filter", "contact record",
                                              "other Python systems")),
           ("Drake's C++", ("Drake's C++ (plant, contact, framework)",)))


def _profile_row(segmentation, rows):
    return Derived(f"the sum of {', '.join(rows)} in runs.{segmentation}",
                   lambda d: sum(d["runs"][segmentation]["wall_s_per_simulated_s"][r]
                                 for r in rows))


PROFILE_COLUMNS = (("loop_profile_before.json", "label"), ("loop_profile.json", "label"),
                   ("loop_profile_before.json", "color"), ("loop_profile.json", "color"),
                   ("loop_profile_lines.json", "label"), ("loop_profile_lines.json", "color"))
for label, rows in ROWS_20:
    for col, (source, segmentation) in enumerate(PROFILE_COLUMNS, start=2):
        add(RESULTS_MD, Row(PROFILE_TABLE, label), source,
            (Cell(col), _profile_row(segmentation, rows), "{:.3f}"))
for col, (source, segmentation) in enumerate(PROFILE_COLUMNS, start=2):
    add(RESULTS_MD, Row(PROFILE_TABLE, "total (1 / real-time factor)"), source,
        (Cell(col), f"runs.{segmentation}.real_time_factor", lambda v: f"{1 / v:.2f}"))
add(RESULTS_MD, "The default scenario runs at 0.51 and 0.36 alone on the machine", "loop_profile.json",
    ("0.51 and 0.36", ("runs.label.real_time_factor", "runs.color.real_time_factor"),
     "{:.2f} and {:.2f}"))

HAND_RATE_TABLE = "| hand fitted at | held | median pose error at the grasp |"


def _trials(segmentation, rate, what):
    def of(records):
        chosen = [r for r in records
                  if r["config"]["overrides"].get("estimator.segmentation") == segmentation
                  and r["config"]["overrides"].get("hand_rate") == rate]
        if what == "held":
            return [sum(r["outcome"] == "held" for r in chosen), len(chosen)]
        return statistics.median(r[what] for r in chosen if r[what] is not None)
    return Derived(f"{what} of the trials with {segmentation} masks and hand_rate {rate}", of)


for label, source, segmentation, rate in (
        ("15 Hz, label masks", "hand_rate_speed/trials.jsonl", "label", 15.0),
        ("5 Hz, label masks", "hand_rate_speed/trials.jsonl", "label", 5.0),
        ("15 Hz, colour masks", "hand_rate_speed/trials.jsonl", "color", 15.0),
        ("5 Hz, colour masks", "hand_rate_speed/trials.jsonl", "color", 5.0),
        ("15 Hz, rig 5 mm", "hand_rate/trials.jsonl", "label", 15.0),
        ("5 Hz, rig 5 mm", "hand_rate/trials.jsonl", "label", 5.0)):
    add(RESULTS_MD, Row(HAND_RATE_TABLE, label), source,
        (Cell(2), _trials(segmentation, rate, "held"), lambda v: f"{v[0]}/{v[1]}"),
        (Cell(3), _trials(segmentation, rate, "pose_error_mm"), "{:.2f} mm"),
        (Cell(4), _trials(segmentation, rate, "real_time_factor"), "{:.2f}"))
add(RESULTS_MD, "pose error at the grasp was 3.85 mm at 15 Hz and 4.40 mm at 5 Hz",
    "hand_rate/trials.jsonl",            # the sphere at seed 2, the largest of each rate
    ("3.85 mm", "[17].pose_error_mm", "{:.2f} mm"),
    ("4.40 mm", "[16].pose_error_mm", "{:.2f} mm"))
add(RESULTS_MD, "0.27-0.38 at 15 Hz and at 0.29-0.47 at 5 Hz", "hand_rate_speed/trials.jsonl",
    ("0.29-0.47", ("[13].real_time_factor", "[0].real_time_factor"), "{:.2f}-{:.2f}"),
    ("0.27-0.38", ("[17].real_time_factor", "[1].real_time_factor"), "{:.2f}-{:.2f}"),
    ("0.47", "[0].real_time_factor", "{:.2f}"))
add(RESULTS_MD, "library object at the first three places, label masks: 36 trials",
    "hand_rate/trials.jsonl", ("36 trials", Derived("the trials", len), "{} trials"))
add(README, "and took the real-time factor to 0.51 with label masks and 0.36 with colour",
    "loop_profile.json",
    ("0.51", "runs.label.real_time_factor", "{:.2f}"),
    ("0.36", "runs.color.real_time_factor", "{:.2f}"))
add(README, "0.39 and 0.35 in the same profile", "loop_profile_before.json",
    ("0.39 and 0.35", ("runs.label.real_time_factor", "runs.color.real_time_factor"),
     "{:.2f} and {:.2f}"))
BIAS_TABLE = "| mask | fit | found | found: mm (median / max) |"
for bias in ("exact", "grown 1 px", "grown 2 px", "shrunk 1 px", "shrunk 2 px",
             "right shifted 1 px"):
    g = f"results.{bias}.track"
    figures = [(Cell(3), (f"{g}.found", f"{g}.estimates"), "{}/{}"),
               (Cell(6), (f"{g}.all_mm_median", f"{g}.all_deg_median"), "{:.2f} / {:.2f}")]
    if bias in ("exact", "right shifted 1 px"):
        figures += [(Cell(4), (f"{g}.mm_median", f"{g}.mm_max"), "{:.2f} / {:.2f}"),
                    (Cell(5), (f"{g}.deg_median", f"{g}.deg_max"), "{:.2f} / {:.2f}")]
    add(RESULTS_MD, Row(BIAS_TABLE, bias), "segmentation_bias.json", *figures)
BIAS_MODELS = ("none", "offset", "shift", "offset or shift")
BIAS_ROWS = {"exact": "exact", "grown 1 px": "grown 1 px", "grown 2 px": "grown 2 px",
             "shrunk 1 px": "shrunk 1 px", "shrunk 2 px": "shrunk 2 px",
             "right shifted 1 px": "right shifted 1 px",
             "round, grown 2 px": "grown 2 px, round",
             "round, shrunk 2 px": "shrunk 2 px, round"}
for table, count in (("| mask: within 2 mm and 0.5°, seed 0 / seed 1 |", "within_target"),
                     ("| mask: found but outside the target", "found_outside_target")):
    for label, bias in BIAS_ROWS.items():
        for part, source in enumerate(("segmentation_bias_models.json",
                                       "segmentation_bias_models_seed1.json")):
            add(RESULTS_MD, Row(table, label), source,
                *((Cell(col, part), f"results.{model}.{bias}.track.{count}", "{}")
                  for col, model in enumerate(BIAS_MODELS, start=2)))
BIAS_POSE = "| bench_pose, 250 poses | rotation median / p95 / max |"


def over_contour_fit(mode):
    """A mode's median fit time over the contour fit's tracking in the same run."""
    return Derived(f"results.all.{mode} over label-outline, median ms",
                   lambda data: data["results"]["all"][mode]["optimisation_ms"]["median"]
                   / data["results"]["all"]["label-outline"]["optimisation_ms"]["median"])


for model in ("none", "offset"):
    for seed, source in ((0, f"pose_bias_{model}.json"), (1, f"pose_bias_{model}_seed1.json")):
        for label, mode in (("label masks tracked", "label-track"),
                            ("noisy colour tracked", "noise-track"),
                            ("label masks, cold start", "label")):
            r = f"results.all.{mode}"
            add(RESULTS_MD, Row(BIAS_POSE, f"{label}, {model}, seed {seed}"), source,
                *((Cell(2, part), f"{r}.rotation_deg.{k}", "{:.3f}°")
                  for part, k in enumerate(("median", "p95", "max"))),
                *((Cell(3, part), f"{r}.translation_mm.{k}", "{:.3f}")
                  for part, k in enumerate(("median", "p95", "max"))),
                (Cell(4), f"{r}.not_found_otherwise", "{}"),
                (Cell(5), (f"{r}.optimisation_ms.median", f"{r}.optimisation_ms.p95"),
                 "{:.1f} / {:.1f}"),
                (Cell(6), over_contour_fit(mode), "{:.2f}"))
# Not checked here (issue 20, part 2): the differences and ratios in the bullets under
# the bench_pose table ("0.005-0.011°", "0.02-0.025 mm", "1.3 times", "1.4 times"), which
# are the table's, and the segmentation tables' sums and ranges ("55 of 60", "47 and 45",
# "5.5-6.2 mm", "10-11.5 mm", "12-14 of 30", "2.9-3.8 mm", "up to 7.8 mm", "3.3 mm",
# "0.5-1.3°", the times "11.2-11.3" and so on, in the JSONs' rows), and seed 7's figures
# ("0.83 mm", "7 of 20", "0.51 px", "0.23 px": development runs).
add(RESULTS_MD, "median 6.63 mm when grown by 1 px", "segmentation_bias.json",
    ("6.63 mm", "results.grown 1 px.track.all_mm_median", "{:.2f} mm"))
add(RESULTS_MD, "benchmarks/bench_segmentation_bias.py --poses 6", "segmentation_bias.json",
    ("--poses 6", "poses", "--poses {}"))
# Not checked here (issue 20): docs/results.md's "3 mm" and "19 of 30" (the table's shift
# row), the cold starts' "28/30", "1.1 mm and 0.8°" (the JSON's cold rows); README's
# "39-49%", "a quarter" and "20-22 ms" (the profile's
# rows, checked in docs/results.md's table); "up to 20%" and "9-37%" (the tables' own spreads and
# ratios), "0.26-0.32 s" (the table's sums), "35-40 ms a frame", "41 ms a frame", "12 iterations", "36 at p95" (a one-off
# instrumented run), "20-22 ms" and "about 7 ms" (the profile's rows over 30 renders a
# second), "0.64-0.71 s" (the table), "under 0.3 s" (the table's sum), "0.39 and 0.25"
# (the 5 Hz rows of the table above), "8c9a2ce" (the commit the before profile ran on).
LINES_TABLE = "| tracked from 1 cm / 5° | rotation median / p95 / max |"
for source, seed in (("pose_lines.json", 0), ("pose_lines_seed1.json", 1)):
    for label, mode in (("label masks, lines", "label-track"),
                        ("label masks, contour fit", "label-outline"),
                        ("noisy colour masks, lines", "noise-track"),
                        ("noisy colour masks, contour fit", "noise-outline")):
        r = f"results.all.{mode}"
        add(RESULTS_MD, Row(LINES_TABLE, f"{label}, seed {seed}"), source,
            (Cell(2), tuple(f"{r}.rotation_deg.{k}" for k in ("median", "p95", "max")),
             "{:.3f}° / {:.3f}° / {:.3f}°"),
            (Cell(3), tuple(f"{r}.translation_mm.{k}" for k in ("median", "p95", "max")),
             "{:.3f} / {:.3f} / {:.3f} mm"),
            (Cell(4), (f"{r}.optimisation_ms.median", f"{r}.optimisation_ms.p95"),
             "{:.1f} / {:.1f}"))
add(RESULTS_MD, "(Segmentation adds 0.1 ms for label masks and 4.2 ms for noisy colour",
    "pose_lines.json",
    ("0.1 ms", "results.all.label-track.segmentation_ms", "{:.1f} ms"),
    ("4.2 ms", "results.all.noise-track.segmentation_ms", "{:.1f} ms"))
# Not checked here (issue 20, part 1): the lines' ratios and differences ("2.3 times",
# "0.004-0.006°", "0.01-0.014 mm", "half"), which are the table's; the viewpoint model's
# build times "0.4-0.7 s" and "1.6-2.5 s" (one-off timings of build_viewpoints).
add(RESULTS_MD, "seed 1** (0.668° and 0.844 mm against 0.303° and 0.679 mm with label masks;",
    "pose_lines_seed1.json",
    ("0.668°", "results.all.label-track.rotation_deg.max", "{:.3f}°"),
    ("0.844 mm", "results.all.label-track.translation_mm.max", "{:.3f} mm"),
    ("0.303°", "results.all.label-outline.rotation_deg.max", "{:.3f}°"),
    ("0.679 mm", "results.all.label-outline.translation_mm.max", "{:.3f} mm"),
    ("1.642 mm", "results.all.noise-track.translation_mm.max", "{:.3f} mm"))
add(RESULTS_MD, "fit's (0.605° against 1.179°).", "pose_lines.json",
    ("0.605°", "results.all.label-track.rotation_deg.max", "{:.3f}°"),
    ("1.179°", "results.all.label-outline.rotation_deg.max", "{:.3f}°"))
add(README, Row(POSE, "colour with noise, on correspondence lines"), "pose_lines.json",
    (Cell(2, 0), "results.all.noise-track.rotation_deg.median", "{:.3f}°"),
    (Cell(2, 1), "results.all.noise-track.translation_mm.median", "{:.3f} mm"),
    (Cell(3, 0), "results.all.noise-track.found_max_rotation_deg", "{:.2f}°"),
    (Cell(3, 1), "results.all.noise-track.found_max_translation_mm", "{:.2f} mm"),
    (Cell(4), ("results.all.noise-track.degenerate",
               "results.all.noise-track.not_found_otherwise"), lambda v: str(sum(v))),
    (Cell(5), ("results.all.noise-track.optimisation_ms.median",
               "results.all.noise-track.segmentation_ms"), "{:.1f} ms + {:.1f} ms segmentation"))
TRACKER_TABLE = "| tracker | held | median pose error at the grasp |"
for label, tracker in (("lines", "lines"), ("contour fit", "outline")):
    v = f"variables[estimator.tracker].{tracker}"
    add(RESULTS_MD, Row(TRACKER_TABLE, label), "tracker/summary.json",
        (Cell(2), (f"{v}.held", f"{v}.trials"), "{}/{}"),
        (Cell(3), (f"{v}.pose_error_mm", f"{v}.pose_error_deg"), "{:.2f} mm / {:.2f}°"),
        (Cell(4), f"{v}.real_time_factor", "{:.3f}"))
add(RESULTS_MD, "error at the grasp is larger (0.27° against 0.14°)", "tracker/summary.json",
    ("0.27°", "variables[estimator.tracker].lines.pose_error_deg", "{:.2f}°"),
    ("0.14°", "variables[estimator.tracker].outline.pose_error_deg", "{:.2f}°"))


def paired_ratios(records, segmentation, field, ours, theirs):
    """A sweep's paired real-time factors: for each place (object, seed) of the
    ``segmentation`` trials, the one with ``field`` = ``ours`` over the one with
    ``theirs``."""
    pairs = {}
    for r in records:
        o = r["config"]["overrides"]
        if o["estimator.segmentation"] == segmentation:
            pairs.setdefault((r["object"], r["config"]["seed"]), {})[o[field]] = (
                r["real_time_factor"])
    return [p[ours] / p[theirs] for p in pairs.values()]


def _paired_ratio(segmentation, what):
    def of(records):
        ratios = paired_ratios(records, segmentation, "estimator.tracker", "lines", "outline")
        return {"median": statistics.median(ratios), "min": min(ratios),
                "max": max(ratios)}[what]
    return Derived(f"the {what} over the {segmentation} pairs of lines' real-time factor "
                   "over the contour fit's", of)


all_ratios = Derived("the extremes over every pair of lines' real-time factor over the "
                     "contour fit's", lambda records: [
                         min(_paired_ratio(s, "min").of(records) for s in ("label", "color")),
                         max(_paired_ratio(s, "max").of(records) for s in ("label", "color"))])
add(RESULTS_MD, "real-time factor on lines to its pair's on the contour fit is 0.99 with label",
    "tracker/trials.jsonl",
    ("0.99 with label", _paired_ratio("label", "median"), "{:.2f} with label"))
add(RESULTS_MD, "1.02 with colour masks (0.81-1.35 over the pairs; the cylinder at the first",
    "tracker/trials.jsonl",
    ("1.02 with colour", _paired_ratio("color", "median"), "{:.2f} with colour"),
    ("0.81-1.35", all_ratios, lambda v: f"{v[0]:.2f}-{v[1]:.2f}"))
add(RESULTS_MD, "0.642 on lines and 0.572 on the contour fit)", "tracker/trials.jsonl",
    ("0.642", "[0].real_time_factor", "{:.3f}"),
    ("0.572", "[1].real_time_factor", "{:.3f}"))


def _held(segmentation, tracker):
    def of(records):
        chosen = [r for r in records
                  if r["config"]["overrides"] == {"estimator.segmentation": segmentation,
                                                  "estimator.tracker": tracker}]
        return [sum(r["outcome"] == "held" for r in chosen), len(chosen)]
    return Derived(f"the {segmentation} trials on {tracker} held", of)


add(RESULTS_MD, "Every grasp held either way (on lines", "tracker/trials.jsonl",
    ("lines 30/30 with label", _held("label", "lines"),
     lambda v: f"lines {v[0]}/{v[1]} with label"),
    ("and 30/30 with colour masks, by", _held("color", "lines"),
     lambda v: f"and {v[0]}/{v[1]} with colour masks, by"))
add(RESULTS_MD, "). The loop was no faster:", "tracker/trials.jsonl",
    ("contour fit 30/30 and", _held("label", "outline"),
     lambda v: f"contour fit {v[0]}/{v[1]} and"),
    ("and 30/30)", _held("color", "outline"), lambda v: f"and {v[0]}/{v[1]})"))
# Not checked here (issue 20, the loop on lines): the instrumented run's "145", "115",
# "30", "11.5 ms", "0.15-0.3 s", "223 ms" and "22 ms" (a one-off run of the default
# scenario with the lines' verdicts counted), "half the closed-loop benchmark's" (against
# grasp.json's, checked where it is quoted).
HIDDEN_TABLE = "| search_hidden | held, label / colour |"


def sweep_arm(field, value, segmentation, what):
    """Of a two-way sweep's trials with ``field`` = ``value`` and ``segmentation``: the
    held count and total (``what`` "held"), or the median of a trial's ``what``."""
    def of(records):
        chosen = [r for r in records
                  if r["config"]["overrides"] == {"estimator.segmentation": segmentation,
                                                  field: value}]
        if what == "held":
            return [sum(r["outcome"] == "held" for r in chosen), len(chosen)]
        return statistics.median(r[what] for r in chosen)
    return Derived(f"{what} of the {segmentation} trials with {field} {value}", of)


def sweep_arm_row(table, label, source, field, value):
    """A table row of a two-way sweep's arm: held, pose error at the grasp and real-time
    factor, each label / colour."""
    add(RESULTS_MD, Row(table, label), source,
        (Cell(2, 0), sweep_arm(field, value, "label", "held"), lambda v: f"{v[0]}/{v[1]}"),
        (Cell(2, 1), sweep_arm(field, value, "color", "held"), lambda v: f"{v[0]}/{v[1]}"),
        (Cell(3, 0), sweep_arm(field, value, "label", "pose_error_mm"), "{:.2f}"),
        (Cell(3, 1), sweep_arm(field, value, "color", "pose_error_mm"), "{:.2f} mm"),
        (Cell(4, 0), sweep_arm(field, value, "label", "real_time_factor"), "{:.3f}"),
        (Cell(4, 1), sweep_arm(field, value, "color", "real_time_factor"), "{:.3f}"))


for label, hidden in (("false (the default)", False), ("true (as before)", True)):
    sweep_arm_row(HIDDEN_TABLE, label, "search_hidden/trials.jsonl", "estimator.search_hidden",
                  hidden)


def paired_ratio_figures(anchor, source, field, ours, theirs, label, colour, extremes):
    """The figures of a line quoting a two-way sweep's paired real-time factors (``field``
    = ``ours`` over ``theirs``): the label pairs' median, the colour pairs' median and the
    extremes over every pair, as ``label``, ``colour`` and ``extremes`` quote them."""
    def ratios(segmentation):
        return lambda records: paired_ratios(records, segmentation, field, ours, theirs)

    add(RESULTS_MD, anchor, source,
        (label, Derived("the label pairs' median ratio",
                        lambda r: statistics.median(ratios("label")(r))), "{:.2f} with label"),
        (colour, Derived("the colour pairs' median ratio",
                         lambda r: statistics.median(ratios("color")(r))),
         "{:.2f} with colour"),
        (extremes, Derived("the extremes of the pairs' ratios", lambda r: [
            min(ratios("label")(r) + ratios("color")(r)),
            max(ratios("label")(r) + ratios("color")(r))]),
         lambda v: f"{v[0]:.2f}-{v[1]:.2f}"))


paired_ratio_figures("1.04 with label masks and 1.01 with colour (0.69-1.34 over the pairs)",
                     "search_hidden/trials.jsonl", "estimator.search_hidden", False, True,
                     "1.04 with label", "1.01 with colour", "0.69-1.34")
add(RESULTS_MD, "within the machine's noise (the cylinder at the first place: 0.368 with it off,",
    "search_hidden/trials.jsonl", ("0.368", "[0].real_time_factor", "{:.3f}"),
    ("0.325", "[1].real_time_factor", "{:.3f}"))
MASK_BIAS_TABLE = "| mask_bias | held, label / colour |"
for label, model in (("none (the default)", "none"), ("offset", "offset")):
    sweep_arm_row(MASK_BIAS_TABLE, label, "mask_bias/trials.jsonl", "estimator.mask_bias", model)


paired_ratio_figures("offset over none, is 0.92 with label masks and 0.96 with colour (0.43-2.06",
                     "mask_bias/trials.jsonl", "estimator.mask_bias", "offset", "none",
                     "0.92 with label", "0.96 with colour", "0.43-2.06")
add(RESULTS_MD, "with label masks, 0.663 with none and 0.429 with offset). A colour default",
    "mask_bias/trials.jsonl", ("0.663", "[0].real_time_factor", "{:.3f}"),
    ("0.429", "[1].real_time_factor", "{:.3f}"))
# Not checked here: "22 of the 30 places" and "0.04 mm" (the sweep's pairs and the table).
add(RESULTS_MD, "from 0.524 to 0.128 s a simulated second with label masks", "loop_profile_lines.json",
    ("0.128 s", Derived("the object estimator in runs.label", lambda d: d["runs"]["label"][
        "wall_s_per_simulated_s"]["object estimator (segmentation, fit)"]), "{:.3f} s"))
add(RESULTS_MD, "0.308 with colour masks (half: the colour segmentation stays",
    "loop_profile_lines.json",
    ("0.308 with", Derived("the object estimator in runs.color", lambda d: d["runs"]["color"][
        "wall_s_per_simulated_s"]["object estimator (segmentation, fit)"]), "{:.3f} with"))
add(RESULTS_MD, "default scenario ran at a real-time factor of 0.58 and 0.40.",
    "loop_profile_lines.json",
    ("0.58 and 0.40", ("runs.label.real_time_factor", "runs.color.real_time_factor"),
     "{:.2f} and {:.2f}"))
add(README, "masks) and a half (colour) of its time: 0.58 and 0.40 in a later profile (the",
    "loop_profile_lines.json",
    ("0.58 and 0.40", ("runs.label.real_time_factor", "runs.color.real_time_factor"),
     "{:.2f} and {:.2f}"))
add(RESULTS_MD, "at 0.58 and 0.40 in this session's profile.", "loop_profile_lines.json",
    ("0.58 and 0.40", ("runs.label.real_time_factor", "runs.color.real_time_factor"),
     "{:.2f} and {:.2f}"))
# Not checked here (issue 20, the profile with lines): "a quarter" and "half" (the table's
# ratios), "4 ms a pair" (bench_pose's segmentation, checked there), "0.70-0.79 s", "0.2 s"
# and "0.84 s" (the table's rows); "about 0.4-0.6 ms a Gauss-Newton step of 400 lines"
# (one-off timings of LineTracker.evaluate).


# Issue 20: two-way sweeps without a segmentation arm, the contact model
# (benchmarks/sweeps/contact_model.yaml) and the colour masks' offset under the robust
# protocol (benchmarks/sweeps/mask_bias_robust.yaml).
def places(records, field):
    """A two-way sweep's places (object, seed), each {its value of ``field``: record}."""
    found: dict = {}
    for r in records:
        found.setdefault((r["object"], r["config"]["seed"]), {})[
            r["config"]["overrides"][field]] = r
    return list(found.values())


def held_places(records, field):
    """The places held with both values of ``field``."""
    return [p for p in places(records, field)
            if len(p) == 2 and all(r["outcome"] == "held" for r in p.values())]


def factor_ratios(pairs, ours, theirs):
    """Each place's real-time factor with ``ours`` over its factor with ``theirs``."""
    return [p[ours]["real_time_factor"] / p[theirs]["real_time_factor"] for p in pairs]


def arm(field, value, what, over_held=False):
    """Of the trials with ``field`` = ``value``: the held count and total (``what``
    "held"), or the median of a trial's ``what``, over the places held both ways if
    ``over_held``."""
    def of(records):
        if what == "held":
            chosen = [r for r in records if r["config"]["overrides"][field] == value]
            return [sum(r["outcome"] == "held" for r in chosen), len(chosen)]
        chosen = ([p[value] for p in held_places(records, field)] if over_held else
                  [r for r in records if r["config"]["overrides"][field] == value])
        return statistics.median(r[what] for r in chosen if r[what] is not None)
    return Derived(f"{what} of the trials with {field} {value}"
                   + (", the places held both ways" if over_held else ""), of)


def extremes(values):
    return [min(values), max(values)]


CONTACT = "plant.contact_model"
CONTACT_TABLE = "| contact model | held | median pose error at the grasp"
HYDRO = "hydroelastic_with_fallback"


def contact_ratios(records):
    """Point contact's real-time factor over hydroelastic's, on the places both held."""
    return factor_ratios(held_places(records, CONTACT), "point", HYDRO)


for label, model in (("hydroelastic with the point fallback", HYDRO), ("point", "point")):
    add(RESULTS_MD, Row(CONTACT_TABLE, label), "contact_model/trials.jsonl",
        (Cell(2), arm(CONTACT, model, "held"), lambda v: f"{v[0]}/{v[1]}"),
        (Cell(3), arm(CONTACT, model, "pose_error_mm", over_held=True), "{:.2f} mm"))
add(RESULTS_MD, "places, both contact models side by side: 60 trials). I stopped it after 39,",
    "contact_model/trials.jsonl", ("60 trials", Derived("the trials run", len), "{} trials"))
add(RESULTS_MD, "(the servo's slack was 3.6-5.4 mm, in the approach or the reach).",
    "contact_model/trials.jsonl",
    ("3.6-5.4 mm", Derived("the extremes of the servo's largest slack in the trials not held",
                           lambda rs: extremes([r["servo"]["largest_slack_mm"] for r in rs
                                                if r["outcome"] != "held"])),
     lambda v: f"{v[0]:.1f}-{v[1]:.1f} mm"))
add(RESULTS_MD, "- **The speed.** On the 25 pairs that held, point contact ran 1.84 times",
    "contact_model/trials.jsonl",
    ("25 pairs", Derived("the places both held", lambda rs: len(held_places(rs, CONTACT))),
     "{} pairs"),
    ("1.84 times", Derived("the median ratio", lambda rs: statistics.median(contact_ratios(rs))),
     "{:.2f} times"))
add(RESULTS_MD, "median ratio of the real-time factors; 0.88-3.39).", "contact_model/trials.jsonl",
    ("0.88-3.39", Derived("the ratios' extremes", lambda rs: extremes(contact_ratios(rs))),
     lambda v: f"{v[0]:.2f}-{v[1]:.2f}"))
add(RESULTS_MD, "cylinder at the first place ran at 0.517 with point contact and 0.384 with",
    "contact_model/trials.jsonl", ("0.517", "[0].real_time_factor", "{:.3f}"),
    ("0.384", "[1].real_time_factor", "{:.3f}"))
# Not checked here: the plant's profiles (benchmarks/results/loop_profile_plant/, one run
# each, quoted in their table), the rigid pads' one-off runs and the render counts (one-off
# scripts).

ROBUST_BIAS_TABLE = "| mask_bias (robust protocol) | held, with the hold test |"
ROBUST_BIAS = "estimator.mask_bias"


def robust_bias_ratios(records):
    """The offset's real-time factor over none's, at every place."""
    return factor_ratios(places(records, ROBUST_BIAS), "offset", "none")


for label, model in (("none (the default)", "none"), ("offset", "offset")):
    add(RESULTS_MD, Row(ROBUST_BIAS_TABLE, label), "mask_bias_robust/trials.jsonl",
        (Cell(2), arm(ROBUST_BIAS, model, "held"), lambda v: f"{v[0]}/{v[1]}"),
        (Cell(3), arm(ROBUST_BIAS, model, "pose_error_mm"), "{:.2f} mm"),
        (Cell(4), arm(ROBUST_BIAS, model, "real_time_factor"), "{:.3f}"))
add(RESULTS_MD, "to 1.05 mm, and the offset's error was the smaller at only 10 of the 30 places.",
    "mask_bias_robust/trials.jsonl",
    ("10 of the 30", Derived("the places where the offset's pose error is the smaller", lambda rs: [
        sum(p["offset"]["pose_error_mm"] < p["none"]["pose_error_mm"]
            for p in places(rs, ROBUST_BIAS)), len(places(rs, ROBUST_BIAS))]),
     lambda v: f"{v[0]} of the {v[1]}"))
add(RESULTS_MD, "  (0.77-1.22). The cylinder at the first place ran at 0.133 with none and",
    "mask_bias_robust/trials.jsonl",
    ("0.77-1.22", Derived("the paired ratios' extremes", lambda rs: extremes(
        robust_bias_ratios(rs))), lambda v: f"{v[0]:.2f}-{v[1]:.2f}"),
    ("0.133", "[0].real_time_factor", "{:.3f}"), ("0.114", "[1].real_time_factor", "{:.3f}"))
add(RESULTS_MD, "- **The speed.** The paired ratio of the real-time factors, offset over none,",
    "mask_bias_robust/trials.jsonl",
    ("was 0.98", Derived("the paired ratios' median",
                         lambda rs: statistics.median(robust_bias_ratios(rs))), "was {:.2f}"))


# Issue 20, part 4: the profile before and after the hand's fit on camera frames.
FRAMES_TABLE = "| wall s per simulated s, label / colour masks | before | after |"


def profile_row(row, segmentation):
    """A profile's row, wall s per simulated s ("total": the run's wall time over its
    simulated time)."""
    def of(data):
        run = data["runs"][segmentation]
        return (run["wall_s"] / run["simulated_s"] if row == "total"
                else run["wall_s_per_simulated_s"][row])
    return Derived(f"the {row} row with {segmentation} masks", of)


for label, row in (("rendering: label images", "rendering: label images"),
                   ("hand estimator", "hand estimator"),
                   ("Drake's C++", "Drake's C++ (plant, contact, framework)"),
                   ("total", "total")):
    for column, source in ((2, "loop_profile_frames_before.json"), (3, "loop_profile_frames.json"),
                           (4, "loop_profile_frames_again.json")):
        add(RESULTS_MD, Row(FRAMES_TABLE, label), source,
            (Cell(column, 0), profile_row(row, "label"), "{:.3f}"),
            (Cell(column, 1), profile_row(row, "color"), "{:.3f}"))
for anchor, source, (label_rtf, colour_rtf) in (
        ("(real-time factors 0.401 and 0.297 before,", "loop_profile_frames_before.json",
         ("0.401", "0.297")),
        ("0.423 and 0.308 after, and 0.398 and 0.257 again).", "loop_profile_frames.json",
         ("0.423", "0.308")),
        ("0.423 and 0.308 after, and 0.398 and 0.257 again).", "loop_profile_frames_again.json",
         ("0.398", "0.257"))):
    add(RESULTS_MD, anchor, source, (label_rtf, "runs.label.real_time_factor", "{:.3f}"),
        (colour_rtf, "runs.color.real_time_factor", "{:.3f}"))
# Not checked here: "15-20%" and "5-11%" (the table's label-image row).


# Issue 20, part 5: the inner loops compiled. bench_pose before and after, side by side
# (seeds 0 and 1) and alone (seed 0).
COMPILED_TABLE = "| fit ms, median / p95 | seed 0, before |"
COMPILED_MODES = (("tracked on lines, label masks", "label-track"),
                  ("tracked on lines, noisy colour masks", "noise-track"),
                  ("tracked by the contour fit, label masks", "label-outline"),
                  ("cold start, label masks", "label"),
                  ("cold start, noisy colour masks", "color-noise"))
for label, mode in COMPILED_MODES:
    r = f"results.all.{mode}.optimisation_ms"
    for column, source in ((2, "pose_compiled_before.json"), (3, "pose_compiled.json"),
                           (4, "pose_compiled_before_seed1.json"),
                           (5, "pose_compiled_seed1.json")):
        add(RESULTS_MD, Row(COMPILED_TABLE, label), source,
            (Cell(column, 0), f"{r}.median", "{:.1f}"), (Cell(column, 1), f"{r}.p95", "{:.1f}"))
add(RESULTS_MD, "- **The noisy colour masks' segmentation takes 2.66 ms a pair, from 6.41**",
    "pose_compiled.json", ("2.66 ms", "results.all.noise-track.segmentation_ms", "{:.2f} ms"))
add(RESULTS_MD, "- **The noisy colour masks' segmentation takes 2.66 ms a pair, from 6.41**",
    "pose_compiled_before.json", ("6.41", "results.all.noise-track.segmentation_ms", "{:.2f}"))
add(RESULTS_MD, "1.89 from 5.67 on seed 1).", "pose_compiled_seed1.json",
    ("1.89", "results.all.noise-track.segmentation_ms", "{:.2f}"))
add(RESULTS_MD, "1.89 from 5.67 on seed 1).", "pose_compiled_before_seed1.json",
    ("5.67", "results.all.noise-track.segmentation_ms", "{:.2f}"))
add(RESULTS_MD, "rotation error is 0.016° against 0.121°. But it is 0.983 mm off, against 0.844 mm,",
    "pose_compiled_seed1.json",
    ("0.983 mm", "results.all.label-track.translation_mm.max", "{:.3f} mm"))
add(RESULTS_MD, "rotation error is 0.016° against 0.121°. But it is 0.983 mm off, against 0.844 mm,",
    "pose_compiled_before_seed1.json",
    ("0.844 mm", "results.all.label-track.translation_mm.max", "{:.3f} mm"))
add(RESULTS_MD, "rotation p95 fell from 0.119° to 0.100°, and the noisy colour masks' tracked",
    "pose_compiled_before_seed1.json",
    ("0.119°", "results.disk.label-track.rotation_deg.p95", "{:.3f}°"))
add(RESULTS_MD, "rotation p95 fell from 0.119° to 0.100°, and the noisy colour masks' tracked",
    "pose_compiled_seed1.json", ("0.100°", "results.disk.label-track.rotation_deg.p95", "{:.3f}°"))
add(RESULTS_MD, "translation median rose from 0.090 to 0.092 mm.", "pose_compiled_before_seed1.json",
    ("0.090", "results.all.noise-track.translation_mm.median", "{:.3f}"))
add(RESULTS_MD, "translation median rose from 0.090 to 0.092 mm.", "pose_compiled_seed1.json",
    ("0.092 mm", "results.all.noise-track.translation_mm.median", "{:.3f} mm"))
ALONE_TABLE = "| seed 0, alone, ms median / p95 | before | after |"
for label, mode in COMPILED_MODES[:2] + COMPILED_MODES[3:]:
    r = f"results.all.{mode}.optimisation_ms"
    for column, source in ((2, "pose_compiled_alone_before.json"),
                           (3, "pose_compiled_alone.json")):
        add(RESULTS_MD, Row(ALONE_TABLE, label), source,
            (Cell(column, 0), f"{r}.median", "{:.1f}"), (Cell(column, 1), f"{r}.p95", "{:.1f}"))


def target_figure(what):
    """The number of a benchmark target's measured figure ("14.6 ms" -> 14.6)."""
    return Derived(f"the measured figure of the target {what!r}", lambda data: float(next(
        t for t in data["targets"] if t["what"] == what)["measured"].split()[0]))


TRACKING_TARGET = target_figure("issue 20: tracking (p95, with segmentation)")
COLD_TARGET = target_figure("issue 20: cold start (p95, with segmentation)")
add(RESULTS_MD, "the targets' figures are 14.6 ms for tracking at p95 (from 35.5) and 174.7 ms",
    "pose_compiled_alone.json", ("14.6 ms", TRACKING_TARGET, "{:.1f} ms"),
    ("174.7 ms", COLD_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "the targets' figures are 14.6 ms for tracking at p95 (from 35.5) and 174.7 ms",
    "pose_compiled_alone_before.json", ("35.5", TRACKING_TARGET, "{:.1f}"))
add(RESULTS_MD, "start at p95 (from 405.6). The bottle is the slowest object",
    "pose_compiled_alone_before.json", ("405.6", COLD_TARGET, "{:.1f}"))
add(RESULTS_MD, "With the segmentation (1.81 ms for the noisy colour masks, 0.08 ms for label masks),",
    "pose_compiled_alone.json",
    ("1.81 ms", "results.all.noise-track.segmentation_ms", "{:.2f} ms"),
    ("0.08 ms", "results.all.label-track.segmentation_ms", "{:.2f} ms"))
add(RESULTS_MD, "start at p95 (from 405.6). The bottle is the slowest object: its tracking takes 9.5 / 16.8",
    "pose_compiled_alone.json",
    ("9.5", "results.bottle.label-track.optimisation_ms.median", "{:.1f}"),
    ("16.8", "results.bottle.label-track.optimisation_ms.p95", "{:.1f}"))
add(RESULTS_MD, "ms and its cold start 140 / 197 ms. Its non-convex outline is tested at the middle scale",
    "pose_compiled_alone.json",
    ("140", "results.bottle.label.optimisation_ms.median", "{:.0f}"),
    ("197 ms", "results.bottle.label.optimisation_ms.p95", "{:.0f} ms"))
# Not checked here (issue 20, part 5): the table's ratios "0.54-0.61", "0.47-0.48",
# "0.55-0.77"; "252 error figures", "three", "nine", "0.0013" (counted from the JSONs'
# rows); the disk's "0.197 against 0.198 px", "0.016° against 0.121°" (a one-off replay
# of seed 1's disk poses); seed 7's "20 to 11" (a development run).
add(README, "replaced, `benchmarks/bench_kernels.py`). Tracking takes 4.5 ms at the median and",
    "pose_fused_alone.json",
    ("4.5 ms", "results.all.label-track.optimisation_ms.median", "{:.1f} ms"))
add(README, "10.6 ms at p95 with label masks, and a cold start 52 and 102 ms, from 9.0 / 26.0 and",
    "pose_fused_alone.json",
    ("10.6 ms", "results.all.label-track.optimisation_ms.p95", "{:.1f} ms"),
    ("52", "results.all.label.optimisation_ms.median", "{:.0f}"),
    ("102 ms", "results.all.label.optimisation_ms.p95", "{:.0f} ms"))
add(README, "10.6 ms at p95 with label masks, and a cold start 52 and 102 ms, from 9.0 / 26.0 and",
    "pose_compiled_alone_before.json",
    ("9.0", "results.all.label-track.optimisation_ms.median", "{:.1f}"),
    ("26.0", "results.all.label-track.optimisation_ms.p95", "{:.1f}"))
add(README, "179 / 386 ms before any of them (docs/results.md, \"The inner loops compiled\" and \"The",
    "pose_compiled_alone_before.json",
    ("179", "results.all.label.optimisation_ms.median", "{:.0f}"),
    ("386 ms", "results.all.label.optimisation_ms.p95", "{:.0f} ms"))
KERNELS_TABLE = "| µs a call: ours / the peer's (the peer's over ours) | cylinder | bottle |"
for k, label in enumerate(("crossings of the 200 lines", "the contour generator",
                           "200 outline tangents", "200 signed-distance samples",
                           "the nearest sample within 3 px", "the colour mask")):
    for column, first in ((2, 0), (3, 6)):
        r = f"rows[{first + k}]"
        add(RESULTS_MD, Row(KERNELS_TABLE, label), "kernels.json",
            (Cell(column, 0), f"{r}.ours_us", "{:.1f}"),
            (Cell(column, 1), (f"{r}.peer_us", f"{r}.ratio"), "{:.1f} ({:.1f})"))
add(RESULTS_MD, "process's first cold start of the bottle took 5.50 s and its first tracked fit 1.82 s",
    "kernels.json", ("5.50 s", "first_calls_s.empty_cache.cold_start", "{:.2f} s"),
    ("1.82 s", "first_calls_s.empty_cache.tracked", "{:.2f} s"))
add(RESULTS_MD, "with an empty cache, and 0.52 s and 0.033 s with the cache that run left.",
    "kernels.json", ("0.52 s", "first_calls_s.cached.cold_start", "{:.2f} s"),
    ("0.033 s", "first_calls_s.cached.tracked", "{:.3f} s"))
add(README, "a first cold start and tracked fit took 12.7 s, once.",
    "kernels_steps.json", ("12.7 s", Derived("the empty cache's cold start and tracked fit", lambda d: (
        d["first_calls_s"]["empty_cache"]["cold_start"] + d["first_calls_s"]["empty_cache"]["tracked"])),
        "{:.1f} s"))
COMPILED_PROFILE = "| wall s per simulated s, label / colour masks | 3c406b4, before |"
for label, row in (("object estimator", "object estimator (segmentation, fit)"),
                   ("hand estimator", "hand estimator"),
                   ("Drake's C++", "Drake's C++ (plant, contact, framework)"),
                   ("total", "total")):
    for column, source in ((2, "loop_profile_compiled_before.json"),
                           (3, "loop_profile_compiled.json")):
        add(RESULTS_MD, Row(COMPILED_PROFILE, label), source,
            (Cell(column, 0), profile_row(row, "label"), "{:.3f}"),
            (Cell(column, 1), profile_row(row, "color"), "{:.3f}"))
add(RESULTS_MD, "factors 0.315 and 0.286 before, 0.384 and 0.232 after) say little about the change.",
    "loop_profile_compiled_before.json",
    ("0.315", "runs.label.real_time_factor", "{:.3f}"),
    ("0.286", "runs.color.real_time_factor", "{:.3f}"))
add(RESULTS_MD, "factors 0.315 and 0.286 before, 0.384 and 0.232 after) say little about the change.",
    "loop_profile_compiled.json",
    ("0.384", "runs.label.real_time_factor", "{:.3f}"),
    ("0.232", "runs.color.real_time_factor", "{:.3f}"))
# Not checked here: "14-47%", "-14%" and "+56%" (the table's ratios).


# Issue 20, part 5: the closed loop's first half before and after, side by side.
PAIR_TABLE = "| closed loop, places 0-4 | held, label / colour |"


def compiled_arm(segmentation, what):
    """Of one arm's trials with ``segmentation``: "held" as held/total, or a median."""
    def of(records):
        chosen = [r for r in records
                  if r["config"]["overrides"]["estimator.segmentation"] == segmentation]
        if what == "held":
            return f"{sum(r['outcome'] == 'held' for r in chosen)}/{len(chosen)}"
        return statistics.median(r[what] for r in chosen)
    return Derived(f"{what} of the {segmentation} trials", of)


for label, source in (("3c406b4, before", "compiled/before/trials.jsonl"),
                      ("5bbdd9a, after", "compiled/after/trials.jsonl")):
    add(RESULTS_MD, Row(PAIR_TABLE, label), source,
        *((Cell(2, part), compiled_arm(s, "held"), "{}")
          for part, s in enumerate(("label", "color"))),
        (Cell(3, 0), compiled_arm("label", "pose_error_mm"), "{:.2f}"),
        (Cell(3, 1), compiled_arm("color", "pose_error_mm"), "{:.2f} mm"),
        *((Cell(4, part), compiled_arm(s, "real_time_factor"), "{:.3f}")
          for part, s in enumerate(("label", "color"))))
WALL = Derived("the trials' wall time in all, min", lambda rs: sum(r["wall_time_s"] for r in rs) / 60)
add(RESULTS_MD, "- Each arm's trials took 39.6 min (before) and 38.1 min (after) of wall time in all.",
    "compiled/before/trials.jsonl", ("39.6 min", WALL, "{:.1f} min"))
add(RESULTS_MD, "five places, label and colour masks, the easy protocol; 60 trials) ran on 3c406b4",
    "compiled/before/trials.jsonl", ("60 trials", Derived("the trials run", len), "{} trials"))
add(RESULTS_MD, "- Each arm's trials took 39.6 min (before) and 38.1 min (after) of wall time in all.",
    "compiled/after/trials.jsonl", ("38.1 min", WALL, "{:.1f} min"))
add(RESULTS_MD, "five places, label and colour masks, the easy protocol; 60 trials) ran on 3c406b4",
    "compiled/after/trials.jsonl", ("60 trials", Derived("the trials run", len), "{} trials"))
# Not checked here (issue 20, part 5): the paired ratios "1.00", "0.76-1.37", "1.07" and
# "0.59-1.40", which pair records of the two files; "a fifth", "a third to a half" (the
# profile's rows).
add(RESULTS_MD, "at 0.521 after.", "compiled/after/trials.jsonl",
    ("0.521", "[0].real_time_factor", "{:.3f}"))
add(RESULTS_MD, "The first, the cylinder at the first place with label masks, ran at 0.446 before and",
    "compiled/before/trials.jsonl", ("0.446", "[0].real_time_factor", "{:.3f}"))


# Issue 20, part 6: the fits' glue compiled. bench_pose before and after, side by side
# (seeds 0 and 1).
FUSED_TABLE = "| part 6, fit ms, median / p95 | seed 0, before |"
for label, mode in COMPILED_MODES:
    r = f"results.all.{mode}.optimisation_ms"
    for column, source in ((2, "pose_fused_before.json"), (3, "pose_fused.json"),
                           (4, "pose_fused_before_seed1.json"), (5, "pose_fused_seed1.json")):
        add(RESULTS_MD, Row(FUSED_TABLE, label), source,
            (Cell(column, 0), f"{r}.median", "{:.1f}"), (Cell(column, 1), f"{r}.p95", "{:.1f}"))
add(RESULTS_MD, "- **The bottle is still the slowest object.** Its tracking took 10.4 / 17.5 ms (from",
    "pose_fused.json",
    ("10.4", "results.bottle.label-track.optimisation_ms.median", "{:.1f}"),
    ("17.5 ms", "results.bottle.label-track.optimisation_ms.p95", "{:.1f} ms"))
add(RESULTS_MD, "13.0 / 25.0) and its cold start 113 / 172 ms (from 176 / 333) on seed 0. Its outline",
    "pose_fused_before.json",
    ("13.0", "results.bottle.label-track.optimisation_ms.median", "{:.1f}"),
    ("25.0", "results.bottle.label-track.optimisation_ms.p95", "{:.1f}"),
    ("176", "results.bottle.label.optimisation_ms.median", "{:.0f}"),
    ("333", "results.bottle.label.optimisation_ms.p95", "{:.0f}"))
add(RESULTS_MD, "13.0 / 25.0) and its cold start 113 / 172 ms (from 176 / 333) on seed 0. Its outline",
    "pose_fused.json",
    ("113", "results.bottle.label.optimisation_ms.median", "{:.0f}"),
    ("172 ms", "results.bottle.label.optimisation_ms.p95", "{:.0f} ms"))
add(RESULTS_MD, "moved: the disk's cold-start translation median is 0.070 mm before and 0.065 mm after",
    "pose_fused_before_seed1.json",
    ("0.070 mm", "results.disk.label.translation_mm.median", "{:.3f} mm"))
add(RESULTS_MD, "moved: the disk's cold-start translation median is 0.070 mm before and 0.065 mm after",
    "pose_fused_seed1.json",
    ("0.065 mm", "results.disk.label.translation_mm.median", "{:.3f} mm"))
add(RESULTS_MD, "with label masks (0.074 and 0.069 mm with colour masks). Part 5's run of code that",
    "pose_fused_before_seed1.json",
    ("0.074", "results.disk.color.translation_mm.median", "{:.3f}"))
add(RESULTS_MD, "with label masks (0.074 and 0.069 mm with colour masks). Part 5's run of code that",
    "pose_fused_seed1.json",
    ("0.069 mm", "results.disk.color.translation_mm.median", "{:.3f} mm"))
add(RESULTS_MD, "gives the same results gave 0.065 mm (`pose_compiled_seed1.json`), and so did a",
    "pose_compiled_seed1.json",
    ("0.065 mm", "results.disk.label.translation_mm.median", "{:.3f} mm"))
# Not checked here (issue 20, part 6): the ratios "0.52-0.55", "0.52-0.62", "0.63-0.67",
# "0.60-0.65", "0.71-0.84", "0.68-0.78" (of the table's cells); "252 error figures" and
# "three" (counted from the JSONs' rows); the one-off comparison's "80", "2e-14", "8e-10"
# and "1.3 × 10^4"; the replay's "50"; "19 frusta", "about 80 times".
FUSED_PROFILE = "| part 6, wall s per simulated s, label / colour masks | 840d510, before |"
for label, row in (("object estimator", "object estimator (segmentation, fit)"),
                   ("hand estimator", "hand estimator"),
                   ("Drake's C++", "Drake's C++ (plant, contact, framework)"),
                   ("total", "total")):
    for column, source in ((2, "loop_profile_fused_before.json"), (3, "loop_profile_fused.json")):
        add(RESULTS_MD, Row(FUSED_PROFILE, label), source,
            (Cell(column, 0), profile_row(row, "label"), "{:.3f}"),
            (Cell(column, 1), profile_row(row, "color"), "{:.3f}"))
add(RESULTS_MD, "masks and 10% with colour masks. The real-time factors were 0.482 and 0.318 before, and",
    "loop_profile_fused_before.json",
    ("0.482", "runs.label.real_time_factor", "{:.3f}"),
    ("0.318", "runs.color.real_time_factor", "{:.3f}"))
add(RESULTS_MD, "0.478 and 0.343 after: Drake's C++ and the colour renders set the pace.",
    "loop_profile_fused.json",
    ("0.478", "runs.label.real_time_factor", "{:.3f}"),
    ("0.343", "runs.color.real_time_factor", "{:.3f}"))
# Not checked here: "16-20%", "11-34%", "13%" and "10%" (the table's ratios).


# Issue 20, part 6: the closed loop's first half before and after, side by side.
FUSED_PAIR = "| part 6, closed loop, places 0-4 | held, label / colour |"
for label, source in (("840d510, before", "fused/before/trials.jsonl"),
                      ("68cf79a, after", "fused/after/trials.jsonl")):
    add(RESULTS_MD, Row(FUSED_PAIR, label), source,
        *((Cell(2, part), compiled_arm(s, "held"), "{}")
          for part, s in enumerate(("label", "color"))),
        (Cell(3, 0), compiled_arm("label", "pose_error_mm"), "{:.2f}"),
        (Cell(3, 1), compiled_arm("color", "pose_error_mm"), "{:.2f} mm"),
        *((Cell(4, part), compiled_arm(s, "real_time_factor"), "{:.3f}")
          for part, s in enumerate(("label", "color"))))
    add(RESULTS_MD, "- Each arm's trials took 26.0 min of wall time in all. The first, the cylinder at the",
        source, ("26.0 min", WALL, "{:.1f} min"))
add(RESULTS_MD, "first place with label masks, ran at 0.518 before and at 0.601 after.",
    "fused/before/trials.jsonl", ("0.518", "[0].real_time_factor", "{:.3f}"))
add(RESULTS_MD, "first place with label masks, ran at 0.518 before and at 0.601 after.",
    "fused/after/trials.jsonl", ("0.601", "[0].real_time_factor", "{:.3f}"))
# Not checked here (issue 20, part 6): "every trial's pose error ... the same" and the
# paired ratios "0.99", "0.62-1.17", "1.03", "0.91-1.22", which pair records of the two
# files; "60 trials".
FUSED_ALONE = "| seed 0, alone, ms median / p95 | part 5 | part 6 |"
for label, mode in COMPILED_MODES[:2] + COMPILED_MODES[3:]:
    r = f"results.all.{mode}.optimisation_ms"
    for column, source in ((2, "pose_compiled_alone.json"), (3, "pose_fused_alone.json")):
        add(RESULTS_MD, Row(FUSED_ALONE, label), source,
            (Cell(column, 0), f"{r}.median", "{:.1f}"), (Cell(column, 1), f"{r}.p95", "{:.1f}"))
add(RESULTS_MD, "With the segmentation (1.92 ms for the noisy colour masks, 0.08 ms for label masks), the",
    "pose_fused_alone.json",
    ("1.92 ms", "results.all.noise-track.segmentation_ms", "{:.2f} ms"),
    ("0.08 ms", "results.all.label-track.segmentation_ms", "{:.2f} ms"))
add(RESULTS_MD, "targets' figures are 11.8 ms for tracking at p95 and 102.1 ms for the cold start at",
    "pose_fused_alone.json", ("11.8 ms", TRACKING_TARGET, "{:.1f} ms"),
    ("102.1 ms", COLD_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "(part 6) it is 11.8 ms at p95 with the segmentation, alone on the machine (14.6 ms",
    "pose_fused_alone.json", ("11.8 ms", TRACKING_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "(part 6) it is 11.8 ms at p95 with the segmentation, alone on the machine (14.6 ms",
    "pose_compiled_alone.json", ("14.6 ms", TRACKING_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  in time, and to 0.86-0.90 side by side. It was 102.1 ms at p95 alone after part 6",
    "pose_fused_alone.json", ("102.1 ms", COLD_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  (174.7 ms after part 5 and 405.6 ms before it; 52 ms at the median), and 136-145 ms in",
    "pose_compiled_alone.json", ("174.7 ms", COLD_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  (174.7 ms after part 5 and 405.6 ms before it; 52 ms at the median), and 136-145 ms in",
    "pose_fused_alone.json", ("52 ms", "results.all.label.optimisation_ms.median", "{:.0f} ms"))
add(RESULTS_MD, "  part 6's side-by-side runs. The bottle's cold starts are the tail (133 ms at p95",
    "pose_fused_alone.json", ("133 ms", "results.bottle.label.optimisation_ms.p95", "{:.0f} ms"))
add(RESULTS_MD, "  (174.7 ms after part 5 and 405.6 ms before it; 52 ms at the median), and 136-145 ms in",
    "pose_fused.json", ("145 ms", COLD_TARGET, "{:.0f} ms"))
add(RESULTS_MD, "  (174.7 ms after part 5 and 405.6 ms before it; 52 ms at the median), and 136-145 ms in",
    "pose_fused_seed1.json", ("136", COLD_TARGET, "{:.0f}"))
# Not checked here: "4.4-4.5 ms at the median" (the alone table's cells), and
# the targets' part 6 sentence on the real-time factor ("11-34%", "10-13%", "0.99",
# "1.03"), figures of the tables above.
add(RESULTS_MD, "  (174.7 ms after part 5 and 405.6 ms before it; 52 ms at the median), and 136-145 ms in",
    "pose_compiled_alone_before.json", ("405.6 ms", COLD_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  after part 5, 35.5 ms before it; 4.4-4.5 ms at the median). With the steps compiled",
    "pose_compiled_alone_before.json", ("35.5 ms", TRACKING_TARGET, "{:.1f} ms"))
FUSED_KERNELS = "| part 6, µs a call: ours / the peer's (the peer's over ours) | cylinder | bottle |"
for k, label in enumerate(("a camera's contour samples", "their mask side",
                           "200 lines' terms at the finest scale", "the outline points' spacing")):
    for column, first in ((2, 6), (3, 16)):
        r = f"rows[{first + k}]"
        add(RESULTS_MD, Row(FUSED_KERNELS, label), "kernels_fused.json",
            (Cell(column, 0), f"{r}.ours_us", "{:.1f}"),
            (Cell(column, 1), (f"{r}.peer_us", f"{r}.ratio"), "{:.1f} ({:.1f})"))
add(RESULTS_MD, "of the bottle took 8.25 s and its first tracked fit 4.07 s with an empty cache (5.50 s and",
    "kernels_fused.json", ("8.25 s", "first_calls_s.empty_cache.cold_start", "{:.2f} s"),
    ("4.07 s", "first_calls_s.empty_cache.tracked", "{:.2f} s"))
add(RESULTS_MD, "1.82 s in part 5), and 0.67 s and 0.059 s with the cache that run left. Writing the line",
    "kernels_fused.json", ("0.67 s", "first_calls_s.cached.cold_start", "{:.2f} s"),
    ("0.059 s", "first_calls_s.cached.tracked", "{:.3f} s"))
add(RESULTS_MD, "of the bottle took 8.25 s and its first tracked fit 4.07 s with an empty cache (5.50 s and",
    "kernels.json", ("5.50 s", "first_calls_s.empty_cache.cold_start", "{:.2f} s"))
add(RESULTS_MD, "1.82 s in part 5), and 0.67 s and 0.059 s with the cache that run left. Writing the line",
    "kernels.json", ("1.82 s", "first_calls_s.empty_cache.tracked", "{:.2f} s"))
# Not checked here: the one-off compile timings "4.8 s" and "1.3 s".


# Issue 20, part 7: the steps compiled. The kernels beside their peers, bench_pose before
# and after side by side (seeds 0 and 1) and alone, the profile and the closed loop.
STEPS_KERNELS = "| part 7, µs a call: ours / the peer's (the peer's over ours) | cylinder | bottle |"
for k, label in enumerate(("the Huber cost of a camera's residuals",
                           "their reweighted normal equations", "the hold of the unseen turn")):
    for column, first in ((2, 10), (3, 23)):
        r = f"rows[{first + k}]"
        add(RESULTS_MD, Row(STEPS_KERNELS, label), "kernels_steps.json",
            (Cell(column, 0), f"{r}.ours_us", "{:.1f}"),
            (Cell(column, 1), (f"{r}.peer_us", f"{r}.ratio"), "{:.1f} ({:.1f})"))
STEPS_TABLE = "| part 7, fit ms, median / p95 | seed 0, before |"
for label, mode in COMPILED_MODES:
    r = f"results.all.{mode}.optimisation_ms"
    for column, source in ((2, "pose_steps_before.json"), (3, "pose_steps.json"),
                           (4, "pose_steps_before_seed1.json"), (5, "pose_steps_seed1.json")):
        add(RESULTS_MD, Row(STEPS_TABLE, label), source,
            (Cell(column, 0), f"{r}.median", "{:.1f}"), (Cell(column, 1), f"{r}.p95", "{:.1f}"))
add(RESULTS_MD, "- **The bottle is the cold start's tail**: 133.8 ms at p95 with label masks after (168.1",
    "pose_steps.json", ("133.8 ms", "results.bottle.label.optimisation_ms.p95", "{:.1f} ms"))
add(RESULTS_MD, "- **The bottle is the cold start's tail**: 133.8 ms at p95 with label masks after (168.1",
    "pose_steps_before.json", ("168.1", "results.bottle.label.optimisation_ms.p95", "{:.1f}"))
add(RESULTS_MD, "thousandth. On seed 1 three are not: the disk's cold-start translation medians, 0.065",
    "pose_steps_before_seed1.json",
    ("0.065", "results.disk.label.translation_mm.median", "{:.3f}"))
add(RESULTS_MD, "mm before and 0.070 mm after with label masks (0.069 and 0.074 mm with colour masks).",
    "pose_steps_seed1.json",
    ("0.070 mm", "results.disk.label.translation_mm.median", "{:.3f} mm"),
    ("0.074 mm", "results.disk.color.translation_mm.median", "{:.3f} mm"))
add(RESULTS_MD, "mm before and 0.070 mm after with label masks (0.069 and 0.074 mm with colour masks).",
    "pose_steps_before_seed1.json",
    ("0.069", "results.disk.color.translation_mm.median", "{:.3f}"))
# Not checked here (issue 20, part 7): the ratios "10-14%", "0.86-0.90" (also README's),
# "6-30%", "0.85-1.02", "0.87-1.09", "0.80-1.00", "0.85-0.93" (of the table's cells); "252
# error figures" and "three" (counted from the JSONs' rows); the one-off comparison's
# "420", "2e-13" and "1.5e-13"; the replay's "50", "1e-9 mm", "3e-8°" and "0.070 mm"; the
# demo's "0.18 mm" and "0.21 mm" (one-off runs); the distance transform's "60", "6e-5 px",
# "4e-6 px", "1.55 ms" and "1.18 ms" (one-off checks); "19 frusta" and "a quarter"
# (a profile of seed 7's cold starts).
STEPS_ALONE = "| seed 0, alone, ms median / p95 | 1, before |"
STEPS_ALONE_RUNS = ((2, "pose_steps_before_alone.json"), (3, "pose_steps_alone.json"),
                    (4, "pose_steps_alone_fast.json"), (5, "pose_steps_before_alone_again.json"),
                    (6, "pose_steps_alone_again.json"))
for label, mode in COMPILED_MODES[:2] + COMPILED_MODES[3:]:
    r = f"results.all.{mode}.optimisation_ms"
    for column, source in STEPS_ALONE_RUNS:
        add(RESULTS_MD, Row(STEPS_ALONE, label), source,
            (Cell(column, 0), f"{r}.median", "{:.1f}"), (Cell(column, 1), f"{r}.p95", "{:.1f}"))
for column, source in STEPS_ALONE_RUNS:
    add(RESULTS_MD, Row(STEPS_ALONE, "the targets' figures"), source,
        (Cell(column, 0), TRACKING_TARGET, "{:.1f}"), (Cell(column, 1), COLD_TARGET, "{:.1f}"))
add(RESULTS_MD, "start met its target, 77.5 ms at p95; in the other runs of this code it missed it,",
    "pose_steps_alone_fast.json", ("77.5 ms", COLD_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  at 117.2 and 131.5 ms.", "pose_steps_alone.json", ("117.2", COLD_TARGET, "{:.1f}"))
add(RESULTS_MD, "  at 117.2 and 131.5 ms.", "pose_steps_alone_again.json",
    ("131.5 ms", COLD_TARGET, "{:.1f} ms"))
# Not checked here: "0.55-0.57", "0.93", "1.07", "0.82" and "0.90" (ratios of the table's
# cells); the first alone run's "14.5" and "122.5 ms" (its file was overwritten, its log
# kept them).
STEPS_PROFILE = "| part 7, wall s per simulated s, label / colour masks | b4a53f2, before |"
for label, row in (("object estimator", "object estimator (segmentation, fit)"),
                   ("hand estimator", "hand estimator"),
                   ("Drake's C++", "Drake's C++ (plant, contact, framework)"),
                   ("total", "total")):
    for column, source in ((2, "loop_profile_steps_before.json"), (3, "loop_profile_steps.json")):
        add(RESULTS_MD, Row(STEPS_PROFILE, label), source,
            (Cell(column, 0), profile_row(row, "label"), "{:.3f}"),
            (Cell(column, 1), profile_row(row, "color"), "{:.3f}"))
add(RESULTS_MD, "-8% to +1%: a tracked fit in the loop takes few steps. The real-time factors were 0.690",
    "loop_profile_steps_before.json", ("0.690", "runs.label.real_time_factor", "{:.3f}"))
add(RESULTS_MD, "and 0.471 before, and 0.694 and 0.468 after.", "loop_profile_steps_before.json",
    ("0.471", "runs.color.real_time_factor", "{:.3f}"))
add(RESULTS_MD, "and 0.471 before, and 0.694 and 0.468 after.", "loop_profile_steps.json",
    ("0.694", "runs.label.real_time_factor", "{:.3f}"),
    ("0.468", "runs.color.real_time_factor", "{:.3f}"))
# Not checked here: "2.07-2.09" and "1.44-1.45" (the part 6 and part 7 tables' totals) and
# "-8% to +1%" (the table's ratios).
STEPS_PAIR = "| part 7, closed loop, places 0-4 | held, label / colour |"
for label, source in (("b4a53f2, before", "steps/before/trials.jsonl"),
                      ("9cb62aa, after", "steps/after/trials.jsonl")):
    add(RESULTS_MD, Row(STEPS_PAIR, label), source,
        *((Cell(2, part), compiled_arm(s, "held"), "{}")
          for part, s in enumerate(("label", "color"))),
        (Cell(3, 0), compiled_arm("label", "pose_error_mm"), "{:.2f}"),
        (Cell(3, 1), compiled_arm("color", "pose_error_mm"), "{:.2f} mm"),
        *((Cell(4, part), compiled_arm(s, "real_time_factor"), "{:.3f}")
          for part, s in enumerate(("label", "color"))))
add(RESULTS_MD, "- Each arm's trials took 25.2 min (before) and 25.0 min (after) of wall time in all.",
    "steps/before/trials.jsonl", ("25.2 min", WALL, "{:.1f} min"))
add(RESULTS_MD, "- Each arm's trials took 25.2 min (before) and 25.0 min (after) of wall time in all.",
    "steps/after/trials.jsonl", ("25.0 min", WALL, "{:.1f} min"))
add(RESULTS_MD, "  The first, the cylinder at the first place with label masks, ran at 0.447 before and",
    "steps/before/trials.jsonl", ("0.447", "[0].real_time_factor", "{:.3f}"))
add(RESULTS_MD, "  at 0.513 after.", "steps/after/trials.jsonl",
    ("0.513", "[0].real_time_factor", "{:.3f}"))
# Not checked here (issue 20, part 7): "every trial's pose error ... the same" and the
# paired ratios "1.03", "0.81-1.36", "1.01", "0.72-1.37", which pair records of the two
# files; "60 trials".
add(RESULTS_MD, "  (part 7) it is 8.8 ms in the machine's fast state and 14.2-14.9 ms in its slow one.",
    "pose_steps_alone_fast.json", ("8.8 ms", TRACKING_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  (part 7) it is 8.8 ms in the machine's fast state and 14.2-14.9 ms in its slow one.",
    "pose_steps_alone.json", ("14.2", TRACKING_TARGET, "{:.1f}"))
add(RESULTS_MD, "  (part 7) it is 8.8 ms in the machine's fast state and 14.2-14.9 ms in its slow one.",
    "pose_steps_alone_again.json", ("14.9 ms", TRACKING_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  steps compiled (part 7) it is 77.5 ms at p95 alone in the fast state and 117.2-131.5",
    "pose_steps_alone_fast.json", ("77.5 ms", COLD_TARGET, "{:.1f} ms"))
add(RESULTS_MD, "  steps compiled (part 7) it is 77.5 ms at p95 alone in the fast state and 117.2-131.5",
    "pose_steps_alone.json", ("117.2", COLD_TARGET, "{:.1f}"))
add(RESULTS_MD, "  steps compiled (part 7) it is 77.5 ms at p95 alone in the fast state and 117.2-131.5",
    "pose_steps_alone_again.json", ("131.5", COLD_TARGET, "{:.1f}"))
add(RESULTS_MD, "  alone after part 6, with label masks; 134 ms side by side after part 7). The search",
    "pose_steps.json", ("134 ms", "results.bottle.label.optimisation_ms.p95", "{:.0f} ms"))
add(RESULTS_MD, "  with label masks and 0.47 with colour masks (part 7's profile, Drake's C++ then 0.71 s",
    "loop_profile_steps.json", ("0.47", "runs.color.real_time_factor", "{:.2f}"),
    ("0.71 s", profile_row("Drake's C++ (plant, contact, framework)", "label"), "{:.2f} s"))
