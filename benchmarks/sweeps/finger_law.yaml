# Eq. 59 as the paper writes it against the pre-shape law (issue 17): every library
# object at the first three of the closed-loop benchmark's places (cut from ten to fit the
# session), label masks, the hand measured (so that the law is the only difference).
# The nearest target of any style (lookup.palm_first: false), as the recorded results ran.
sweep:
  scenario_text: "{hand_pose: measured, lookup: {palm_first: false}}"
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-2
  grid:
    estimator.segmentation: [label]
    fingers.law: [preshape, paper]
