# The closed-loop benchmark's easy protocol (palm_first.yaml: every library object at
# the ten seeded places of closed_loop_label.yaml, label masks, the palm's pose measured)
# with the receding-horizon servo and with the straight screw in the same run, for
# issue 18's "held rates and real-time factor no worse" (benchmarks/bench_servo.py).
sweep:
  scenario_text: "{hand_pose: measured}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-9
  grid:
    estimator.segmentation: [label]
    servo.planner: [horizon, straight]
