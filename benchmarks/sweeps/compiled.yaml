# The closed-loop benchmark's first half (benchmarks/sweeps/closed_loop.yaml: every
# library object at its first five seeded places, label and colour masks, the easy
# protocol), run on the commit before the estimators' inner loops were compiled (3c406b4)
# and on the one after (issue 20, part 5), one after the other: the held rates, the pose
# errors and the real-time factors of the same 60 trials.
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-4
  grid:
    estimator.segmentation: [label, color]
