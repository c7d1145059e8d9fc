# The closed-loop benchmark's first half (benchmarks/sweeps/closed_loop.yaml: every
# library object at its first five seeded places, label and colour masks, the easy
# protocol), run on the commits before and after a change to the estimators' speed, side
# by side, one worker each: the held rates, the pose errors and the real-time factors of
# the same 60 trials. Issue 20's part 5 (the inner loops compiled: 3c406b4 and 5bbdd9a,
# results/compiled/), part 6 (the fits' glue compiled: 840d510 and 68cf79a,
# results/fused/) and part 7 (the steps compiled: b4a53f2 and 9cb62aa, results/steps/).
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-4
  grid:
    estimator.segmentation: [label, color]
