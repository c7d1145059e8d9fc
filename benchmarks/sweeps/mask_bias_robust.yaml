# The masks' bias under the robust protocol (issue 17's robust.yaml at its first five
# places, seeds 220-224: colour masks on noisy images, the hand estimated, each place's
# own draws of the physics and the calibration, and the hold test), each place tracked
# without the masks' bias (estimator.mask_bias: none) and with the outline offset fitted
# (offset), side by side (issue 20, part 2: the colour masks' default).
sweep:
  scenario_text: "{hand_pose: estimated, hold_test: {enabled: true}, estimator: {segmentation: color}, rig: {noise: 4.0}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 220-224
  grid:
    estimator.mask_bias: [none, offset]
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
