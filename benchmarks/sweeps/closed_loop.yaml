# The closed-loop benchmark (benchmarks/bench_grasp.py): every library object at ten
# seeded random places on the table, with label and with colour masks; 30 s runs.
# The easy protocol: the palm's pose measured on the plant (hand_pose: measured).
sweep:
  scenario_text: "{hand_pose: measured}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-9
  grid:
    estimator.segmentation: [label, color]
