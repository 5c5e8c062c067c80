# A thin flat box lying on the table against the wall (30 mm tall), for the SSG scoop-length check.
objects:
  - {name: flat_box, mass: 0.15, friction: 0.5, shape: box, size: [0.08, 0.15, 0.03]}
