# A rig calibration error of 5 mm and 1° (issue 17): the hand estimated from the images
# against the hand's measured pose, every library object at the first three of the
# closed-loop benchmark's places (cut from ten to fit the session), label masks (so that
# the calibration is the only error added).
# translation: 2.887 mm along each axis (5.0 mm); rpy: 0.01 rad about each (1.0°).
sweep:
  scenario_text: "{rig: {calibration_error: {translation: [0.002887, 0.002887, 0.002887], rpy: [0.01, 0.01, 0.01]}}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-2
  grid:
    estimator.segmentation: [label]
    hand_pose: [estimated, measured]
