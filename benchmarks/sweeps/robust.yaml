# The robust protocol (issue 17): every library object at 20 seeded random places it was
# never tuned on (seeds 220-239; the palm-first choice was found on seeds 200-219, see
# robust_nearest.yaml), each place with its own draws of the physics and the
# calibration, colour masks on noisy images, the hand estimated from the images, and the
# hold test.
# Per-component bounds keep the magnitudes within the issue's: the centre-of-mass offset
# within 1 cm (5.77 mm per axis) and the rig's error within 5 mm and 1° (2.89 mm and
# 0.577° per axis).
sweep:
  scenario_text: "{hand_pose: estimated, hold_test: {enabled: true}, estimator: {segmentation: color}, rig: {noise: 4.0}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 220-239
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
