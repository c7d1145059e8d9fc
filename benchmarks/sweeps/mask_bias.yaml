# The closed-loop benchmark's first half (every library object at its first five seeded
# places, label and colour masks, the easy protocol), tracked on correspondence lines
# without the masks' bias (estimator.mask_bias: none) and with the outline offset fitted
# (offset), in one run (issue 20's part 2).
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-4
  grid:
    estimator.segmentation: [label, color]
    estimator.mask_bias: [none, offset]
