# Issue 18's conveyor: the default scenario's cylinder at ten seeded places (seeds 0-9),
# the table's top moving at 3 cm/s along x from 0.5 s, with the motion filter's
# prediction and without it (benchmarks/bench_servo.py).
sweep:
  scenario_text: "conveyor: {start: 0.5, velocity: [0.03, 0.0]}"
  seeds: 0-9
  grid:
    prediction.predict: [true, false]
  timeout: 900
