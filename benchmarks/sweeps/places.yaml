# 204 grasps: every library object at 34 seeded random places, label masks (the
# resumable-sweep measurement of docs/results.md).
sweep:
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-33
