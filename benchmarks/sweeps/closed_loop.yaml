# The closed-loop benchmark (benchmarks/bench_grasp.py): every library object at ten
# seeded random places on the table, with label and with colour masks; 30 s runs.
# The easy protocol: the palm's pose measured on the plant (hand_pose: measured); the
# nearest target of any style (lookup.palm_first: false), as the recorded results ran.
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-9
  grid:
    estimator.segmentation: [label, color]
