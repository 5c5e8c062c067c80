"""The experiments of the method on novel objects (Exp 1–3, :mod:`.experiments`) and the no-scoop reference
grasp from an optimized hand pose (:mod:`.no_scoop`)."""
