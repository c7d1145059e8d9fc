# The bottle alone at the places of the closed-loop benchmark (benchmarks/sweeps/closed_loop.yaml),
# with label and colour masks: its rows again after a change to the bottle alone.
# The easy protocol: the palm's pose measured on the plant (hand_pose: measured); the
# nearest target of any style (lookup.palm_first: false), as the recorded results ran.
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [bottle]
  seeds: 0-9
  grid:
    estimator.segmentation: [label, color]
