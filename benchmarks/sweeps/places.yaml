# 204 grasps: every library object at 34 seeded random places, label masks (the
# resumable-sweep measurement of docs/results.md).
# The easy protocol: the palm's pose measured on the plant (hand_pose: measured).
sweep:
  scenario_text: "{hand_pose: measured}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-33
