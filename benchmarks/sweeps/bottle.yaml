# The bottle alone at the places of the closed-loop benchmark (benchmarks/sweeps/closed_loop.yaml),
# with label and colour masks: its rows again after a change to the bottle alone.
sweep:
  objects: [bottle]
  seeds: 0-9
  grid:
    estimator.segmentation: [label, color]
