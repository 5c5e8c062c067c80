"""The floating wrist both engines put the hand on: the arm is not simulated, a stiff, force-limited
position servo drags {H} toward a target that the env moves every physics step (docs/modelling.md)."""

WRIST_ERP = 0.2
"""Error reduction per 240 Hz step of PyBullet's wrist constraint (PyBullet's default): a time constant of
1/(−ln(1 − 0.2)·240) ≈ 19 ms, which the MuJoCo wrist's servo keeps."""

WRIST_MAX_FORCE = 60.0
"""N (and N·m about each axis); a light arm (UR5/iiwa class) pushes harder, a hand needs no more."""

WRIST_STIFFNESS = WRIST_MAX_FORCE / 0.004
"""N/m (and N·m/rad): the MuJoCo wrist servo's stiffness, the full force at the env's 4 mm anti-windup lead
(``envs.scoop_grasp.WRIST_LEAD``), where PyBullet's constraint, rigid below its limit, saturates; the hand's
weight sags it 0.2 mm."""
