# The hand fitted at 15 Hz (every camera frame) and at 5 Hz (issue 20), under a rig
# calibration error of 5 mm and 1° (rig_error.yaml's: the case the hand's fit is for),
# every library object at the first three of the closed-loop benchmark's places, label
# masks.
sweep:
  scenario_text: "{rig: {calibration_error: {translation: [0.002887, 0.002887, 0.002887], rpy: [0.01, 0.01, 0.01]}}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-2
  grid:
    estimator.segmentation: [label]
    hand_rate: [15.0, 5.0]
