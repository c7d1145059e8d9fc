# The closed-loop benchmark's first half (every library object at its first five seeded
# places, label and colour masks, the easy protocol), tracked on correspondence lines,
# with a fit refused for an object too hidden near its prior returned as it is
# (estimator.search_hidden: false, the default) or searched for (true, as before), in
# one run (issue 20).
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-4
  grid:
    estimator.segmentation: [label, color]
    estimator.search_hidden: [false, true]
