# The closed-loop benchmark's first half (benchmarks/sweeps/closed_loop.yaml: every
# library object at its first five seeded places, label and colour masks, the easy
# protocol) with the object tracked on correspondence lines (estimator.tracker: lines,
# the default) and by the contour fit (outline), in one run (issue 20).
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-4
  grid:
    estimator.segmentation: [label, color]
    estimator.tracker: [lines, outline]
