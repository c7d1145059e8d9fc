# The closed-loop benchmark (benchmarks/bench_grasp.py): every library object at ten
# seeded random places on the table, with label and with colour masks; 30 s runs.
sweep:
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-9
  grid:
    estimator.segmentation: [label, color]
