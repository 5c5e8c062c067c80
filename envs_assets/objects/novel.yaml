# Novel objects (issue 4's experiments): in neither the training nor the design set, never seen by a designed
# scoop or by the selector in training. The first three are the prototypical sphere, cylinder and box of Exp 1.
# Units: m, kg; everyday sizes and masses (typical values, not measurements).
description: Novel evaluation objects (10) for scoop_gym.
objects:
  - {name: novel_sphere, mass: 0.150, friction: 0.6, shape: sphere, radius: 0.040}            # 80 mm ball
  - {name: novel_cylinder, mass: 0.250, friction: 0.5, shape: cylinder, radius: 0.035, height: 0.140}
  - {name: novel_box, mass: 0.300, friction: 0.5, shape: box, size: [0.090, 0.130, 0.060]}
  - {name: glue_stick, mass: 0.040, friction: 0.5, shape: cylinder, radius: 0.012, height: 0.095, pose: lying}
  - {name: paperback_book, mass: 0.450, friction: 0.6, shape: box, size: [0.150, 0.220, 0.030]}
  - {name: jam_jar, mass: 0.350, friction: 0.4, shape: cylinder, radius: 0.040, height: 0.100}
  - {name: cereal_cup, mass: 0.090, friction: 0.5, shape: bowl, radius: 0.060, height: 0.055}
  - {name: travel_mug, mass: 0.220, friction: 0.5, shape: mug, radius: 0.040, height: 0.130}
  - {name: soap_bar, mass: 0.120, friction: 0.3, shape: box, size: [0.090, 0.060, 0.030]}
  - {name: melon_ball, mass: 0.300, friction: 0.7, shape: sphere, radius: 0.055}
