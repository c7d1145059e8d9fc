# The closed-loop benchmark's label-mask half with the palm first (lookup.palm_first, the
# default): every library object at the ten seeded places of closed_loop_label.yaml, the
# palm's pose measured, to set beside that sweep's run with the nearest target of any
# style (benchmarks/bench_grasp.py --sweep this --output results/grasp_palm_first.json).
sweep:
  scenario_text: "{hand_pose: measured}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-9
  grid:
    estimator.segmentation: [label]
