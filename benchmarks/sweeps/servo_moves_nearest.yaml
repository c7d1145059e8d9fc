# Issue 18's fig. 17 cases with the nearest target of any style (a fingertip grasp of the
# cylinder, as when the issue was filed): the default scenario (the cylinder, colour masks, the hand
# estimated) with the object moved once during the approach, by ten moves drawn before
# any run (numpy default_rng(18): time U(0.8, 1.6) s, dx and dy U(-4, 4) cm, dyaw
# U(-0.5, 0.5) rad), each with the receding-horizon servo and with the straight screw
# (benchmarks/bench_servo.py), as servo_moves.yaml but the target the nearest of any style.
sweep:
  scenario_text: "lookup: {palm_first: false}"
  grid:
    servo.planner: [horizon, straight]
    disturbances:
      - [{time: 1.12, offset: [0.0174, -0.0175, -0.417]}]
      - [{time: 1.58, offset: [0.0051, 0.0115, 0.077]}]
      - [{time: 1.18, offset: [-0.0302, -0.0149, 0.236]}]
      - [{time: 1.53, offset: [0.0311, 0.0359, -0.475]}]
      - [{time: 1.39, offset: [0.0138, 0.0100, 0.138]}]
      - [{time: 0.90, offset: [0.0101, 0.0230, -0.493]}]
      - [{time: 1.54, offset: [-0.0295, -0.0099, 0.051]}]
      - [{time: 1.29, offset: [0.0040, -0.0090, 0.380]}]
      - [{time: 1.12, offset: [0.0299, -0.0136, 0.126]}]
      - [{time: 1.48, offset: [-0.0304, -0.0263, 0.228]}]
  timeout: 900
