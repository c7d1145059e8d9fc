# The closed-loop grasps that ship with drake_grasp, by name: `drake-grasp simulate
# --scenario NAME`, or `load_scenario("NAME")`. Each names only what differs from the
# defaults; every field, its default and its allowed range is in drake_grasp/config.py
# and the configs it nests (`drake-grasp simulate --scenario NAME --print-scenario`
# prints one whole).

# A cylinder (r 30 mm, h 120 mm, 0.2 kg) in front of the stereo rig, label masks,
# cameras at 15 Hz, the hand's pose estimated from the images: the defaults.
default: {}

# One scenario per library object, each with its default dimensions.
cylinder:
  object: {kind: cylinder}
box:
  object: {kind: box}
sphere:
  object: {kind: sphere}
disk:
  object: {kind: disk}
bottle:
  object: {kind: bottle}
cup:
  object: {kind: cup}

# A user's own solid of revolution: a vase given by its profile of (radius, height)
# points in metres, turned about z. It widens to its belly at 5 cm and narrows to its
# top, so no side is vertical: style 1 takes it by a frictional ring
# (docs/conventions.md).
vase:
  object:
    profile: [[0.0, 0.0], [0.028, 0.0], [0.034, 0.05], [0.026, 0.10], [0.0, 0.10]]
    mass: 0.15

# The robust protocol of the closed-loop benchmark (docs/results.md) at one of its draws:
# an object heavier and more slippery than its model with its centre of mass off its
# centroid, the rig 5 mm and 1° off its calibration, noisy colour images, and the hold
# test (the object pushed with its weight along ±x, ±y, ±z once lifted).
robust:
  object: {mass: 0.4, friction: 0.5, com_offset: [0.004, -0.004, 0.006]}
  rig:
    noise: 4.0
    calibration_error: {translation: [0.002887, 0.002887, 0.002887], rpy: [0.01, 0.01, 0.01]}
  estimator: {segmentation: color}
  hold_test: {enabled: true}
