# The robust protocol (issue 17) with the nearest target of any style taken
# (lookup.palm_first: false), every library object at seeds 200-219. Its results
# (benchmarks/results/robust/robust_nearest/) are of commit 3d8f9db, whose lookup had no
# other choice; the option makes a run of today's code choose the same way.
# Per-component bounds keep the magnitudes within the issue's: the centre-of-mass offset
# within 1 cm (5.77 mm per axis) and the rig's error within 5 mm and 1° (2.89 mm and
# 0.577° per axis).
sweep:
  scenario_text: "{lookup: {palm_first: false}, hand_pose: estimated, hold_test: {enabled: true}, estimator: {segmentation: color}, rig: {noise: 4.0}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 200-219
  random:
    count: 1
    seed: 17
    per_place: true
    uniform:
      object.friction: [0.3, 1.0]
      object.mass: [0.1, 0.6]
      object.com_offset: [[-0.00577, 0.00577], [-0.00577, 0.00577], [-0.00577, 0.00577]]
      rig.calibration_error.translation: [[-0.00289, 0.00289], [-0.00289, 0.00289], [-0.00289, 0.00289]]
      rig.calibration_error.rpy: [[-0.01008, 0.01008], [-0.01008, 0.01008], [-0.01008, 0.01008]]
  timeout: 900
