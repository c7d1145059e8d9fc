# A user's own solid of revolution: a vase given by its profile of (radius, height)
# points in metres, turned about z (defaults: drake_grasp/scenario.py). It widens to its
# belly at 5 cm and narrows to its top, so no side is vertical: style 1 takes it by a
# frictional ring (docs/conventions.md).
object:
  kind: surface_of_revolution
  profile: [[0.0, 0.0], [0.028, 0.0], [0.034, 0.05], [0.026, 0.10], [0.0, 0.10]]
  mass: 0.15
  friction: 0.8
  position: [0.0, 0.15]
segmentation: label
