# 204 grasps: every library object at 34 seeded random places, label masks (the
# resumable-sweep measurement of docs/results.md).
# The easy protocol: the palm's pose measured on the plant (hand_pose: measured); the
# nearest target of any style (lookup.palm_first: false), as the recorded results ran.
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-33
