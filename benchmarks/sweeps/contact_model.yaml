# Point contact against hydroelastic contact (issue 20, part 4: Drake's C++ is the
# largest row of the loop's profile, and hydroelastic contact most of it). The default
# scenario (the palm-first choice, the hand estimated from the images) with label masks,
# every library object at the closed-loop benchmark's first five seeded places, each place
# with the plant's default contact model (hydroelastic with the point fallback) and with
# point contact alone, side by side.
sweep:
  objects: [cylinder, box, sphere, disk, bottle, cup]
  seeds: 0-4
  grid:
    plant.contact_model: [hydroelastic_with_fallback, point]
