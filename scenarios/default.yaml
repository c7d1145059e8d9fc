# The default closed-loop grasp: a cylinder on the table in front of the stereo rig,
# label masks, cameras at 15 Hz. Every field and its default: drake_grasp/scenario.py.
object:
  kind: cylinder
  dimensions: {radius: 0.03, height: 0.12}
  mass: 0.2
  friction: 0.8
  position: [0.0, 0.15]
  yaw: 0.0
segmentation: label
camera_rate: 15.0
duration: 30.0
