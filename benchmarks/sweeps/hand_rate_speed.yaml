# The default scenario's real-time factor with the hand fitted at 15 Hz and at 5 Hz
# (issue 20): the cylinder at the closed-loop benchmark's first five places, label and
# colour masks.
sweep:
  objects: [cylinder]
  seeds: 0-4
  grid:
    estimator.segmentation: [label, color]
    hand_rate: [15.0, 5.0]
