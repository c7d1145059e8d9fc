# Style 2 alone (issue 16): the objects whose palm sites give wrapped targets, at the ten
# seeded places of the closed-loop benchmark, label masks, the loop allowed style 2 only.
# The easy protocol: the palm's pose measured on the plant (hand_pose: measured).
sweep:
  scenario_text: "{hand_pose: measured}"
  objects: [cylinder, bottle, box]
  seeds: 0-9
  grid:
    estimator.segmentation: [label]
    lookup.styles: [[2]]
