# A box on the table in front of the stereo rig (defaults: drake_grasp/scenario.py).
object:
  kind: box
  mass: 0.2
  friction: 0.8
  position: [0.0, 0.15]
segmentation: label
