# Selector training set (SPEC section 2): 2 objects per paradigm shape (sphere, cylinder, cuboid, hollow),
# a plush toy, and one cylinder used both standing and lying -> 10 entries.
# Units: m, kg. Every object rests on the table as given (z up); see scoop_gym/objects/spec.py.
# These are everyday objects, not YCB ones; none of them appears in design.yaml.
# Masses are typical values of the real objects (weighed or from product sheets), not measurements.
description: Selector training objects (10) for scoop_gym.
objects:
  # --- spheres
  - {name: foam_ball, mass: 0.030, friction: 0.9, shape: sphere, radius: 0.040}      # 80 mm PU stress ball
  - {name: wooden_ball, mass: 0.080, friction: 0.5, shape: sphere, radius: 0.030}    # 60 mm beech ball
  # --- cylinders (the chips can is used standing and lying)
  # Chips can as in the YCB object set (Calli et al. 2015), 001: 75 x 250 mm, 0.205 kg (training only).
  - {name: pringles_standing, mass: 0.205, friction: 0.5, shape: cylinder, radius: 0.0375, height: 0.250, pose: standing}
  - {name: pringles_lying, mass: 0.205, friction: 0.5, shape: cylinder, radius: 0.0375, height: 0.250, pose: lying}
  - {name: drink_can, mass: 0.350, friction: 0.4, shape: cylinder, radius: 0.033, height: 0.115}  # full 330 ml can
  # --- cuboids
  # Large flat box lying on a broad face: the case a top grasp cannot take and a scoop must rescue.
  - {name: large_box, mass: 0.300, friction: 0.5, shape: box, size: [0.120, 0.160, 0.070]}
  - {name: tea_box, mass: 0.120, friction: 0.5, shape: box, size: [0.075, 0.135, 0.065]}
  # --- hollow
  - {name: cereal_bowl, mass: 0.250, friction: 0.5, shape: bowl, radius: 0.070, height: 0.065, thickness: 0.006}  # stoneware
  - {name: coffee_mug, mass: 0.300, friction: 0.5, shape: mug, radius: 0.042, height: 0.095, thickness: 0.006, handle: true}  # ceramic
  # --- plush toy: a sitting teddy of merged ellipsoids (scripts/make_meshes.py), ~105 x 112 x 132 mm
  - {name: plush_toy, mass: 0.100, friction: 0.9, mesh: meshes/plush_toy.obj}
