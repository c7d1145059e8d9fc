# Style 2 alone (issue 16): the objects whose palm sites give wrapped targets, at the ten
# seeded places of the closed-loop benchmark, label masks, the loop allowed style 2 only.
sweep:
  objects: [cylinder, bottle, box]
  seeds: 0-9
  grid:
    estimator.segmentation: [label]
    lookup.styles: [[2]]
