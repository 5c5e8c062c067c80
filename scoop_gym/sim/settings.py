"""Solver settings and the physics version, shared by both engines.

``SolverSettings`` fixes the physics step and the control rate for either engine; ``solver_iterations`` and
``cone_friction`` map onto each engine's own solver (docs/engines.md).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SolverSettings:
    """Physics integration settings.

    The defaults are those of physics versions 2 and 3 (:data:`PHYSICS_VERSION`): 360 Hz with a friction
    pyramid, whose trial outcomes agree with a 4× finer step (docs/results.md). Version 1 used 240 Hz with
    PyBullet's friction cone (:data:`PHYSICS_V1`).

    Attributes:
        time_step: physics step, s.
        solver_iterations: sequential-impulse iterations per step.
        substeps: physics steps per control step (control rate = 1 / (time_step * substeps)).
        cone_friction: PyBullet's implicit friction cone (a contact's two tangential rows solved together and
            clipped to |F_t| ≤ μ·N) instead of a friction pyramid (each row clamped to ±μ·N on its own, so
            |F_t| reaches √2·μ·N diagonally; PhysX's and MuJoCo's default). With the pyramid, outcomes
            converge at a coarser step (docs/modelling.md).
    """

    time_step: float = 1.0 / 360.0
    solver_iterations: int = 50
    substeps: int = 9
    cone_friction: bool = False

    @property
    def label(self) -> str:
        """A short description, e.g. ``"360 Hz, 50 iterations, friction pyramid"``."""
        friction = "cone" if self.cone_friction else "pyramid"
        return f"{round(1.0 / self.time_step)} Hz, {self.solver_iterations} iterations, friction {friction}"

    def label_on(self, engine: str) -> str:
        """:attr:`label` for ``engine``: MuJoCo's Newton solver iterates to its tolerance, not a fixed count, and
        its friction is always the elliptic cone (``sim/mujoco/contacts.py`` says why)."""
        if engine != "mujoco":
            return self.label
        return f"{round(1.0 / self.time_step)} Hz, Newton solver, elliptic friction cone"

    @property
    def control_dt(self) -> float:
        """Control period, s."""
        return self.time_step * self.substeps

    @classmethod
    def from_rate(cls, hz: int | None = None, iterations: int | None = None,
                  cone_friction: bool = False) -> SolverSettings:
        """Settings at a physics rate, with the default control rate (40 Hz) and solver.

        Args:
            hz: physics steps per second, a multiple of the control rate (None: the default's, 360).
            iterations: solver iterations per physics step (None: the default's, 50).
            cone_friction: PyBullet's friction cone instead of the pyramid (``from_rate(240, cone_friction=True)``
                is :data:`PHYSICS_V1`).

        Raises:
            ValueError: a rate that is not a multiple of the control rate, or fewer than 1 iteration.
        """
        default = cls()
        control_hz = round(1.0 / default.control_dt)
        hz = round(1.0 / default.time_step) if hz is None else hz
        if hz < control_hz or hz % control_hz:
            raise ValueError(f"the physics rate must be a multiple of the {control_hz} Hz control rate, got {hz} Hz")
        iterations = default.solver_iterations if iterations is None else iterations
        if iterations < 1:
            raise ValueError(f"solver iterations must be >= 1, got {iterations}")
        return cls(1.0 / hz, iterations, hz // control_hz, cone_friction)

    def refined(self, factor: int) -> SolverSettings:
        """The same control rate and solver iterations per step with a ``factor``-times finer
        physics step: the reference that outcomes must agree with (docs/results.md)."""
        return SolverSettings(self.time_step / factor, self.solver_iterations, self.substeps * factor,
                              self.cone_friction)


GRAVITY = 9.81
"""m/s², standard gravity along −z of the world."""


PHYSICS_V1 = SolverSettings(time_step=1.0 / 240.0, substeps=6, cone_friction=True)
"""The solver settings of physics version 1 (``--hz 240 --cone-friction``). With version 3's hands they no longer
reproduce version 1's rollouts; commit 13c5f89 does."""

PHYSICS_VERSION = 5
"""Version of what a rollout computes: the hands, scene, solver settings, env step, task and scripted controller.

Bump it in the commit that changes any rollout on purpose (``tests/test_fingerprints.py`` fails until new
fingerprints are recorded with ``scripts/rollout_fingerprint.py``). The resumable trial logs, the selector's
datasets, design runs and the no-scoop pose cache carry it, so results of the old physics are re-run or
refused instead of being mixed with new ones. Files written before it existed count as version 1.

History:
    1. 240 Hz, 50 iterations, PyBullet's friction cone: 93.6 % agreement with a 4× finer step.
    2. 360 Hz, 50 iterations, friction pyramid: 98.6 % (docs/results.md). Rollouts of versions 1 and 2
       replay at commit 13c5f89 (their fingerprints: that commit's docs/fingerprints/rollouts-v2.json and
       rollouts-v1.json).
    3. Hands from sources (docs/modelling.md): elastic tendon-driven joints (τ = k(σ·q_closed − q)) whose
       tendon motor closes in 1 s; SSG fingers that close onto the original scoop; the SoftHand's kinematics,
       joint ranges and synergy from the public URDF, with an opposable thumb; soft-contact pad friction;
       an acceleration-limited lift; the controller's close phase 1.2 s and episodes of 200 control steps.
       Replays at commit 3957bcc (its fingerprints: docs/fingerprints/rollouts-v3.json).
    4. Damped finger joints (one damping time, 35 ms, at every step) and the scene's settle on the springs;
       the SoftHand's palm, finger bases and thumb from the URDF's palm link, {H} 30 mm from the heel.
       Replays at commit 17011fc.
    5. PyBullet's F/T reading sees every contact, friction included (the hand's balance over the last physics
       step; its contact points miss the friction of pairs with rolling friction); capsule phalanges on both
       engines, the evaluator's shape (hands/kinematics.py); the SSG without the withdrawn rule that its free
       fingers close onto the plate: closed angles in proportion to the tendon's moment arms (one spring for
       the three modules), open fingers tilted 58.4° so that they end above scoop 1A's tip (docs/modelling.md).
"""


MUJOCO_MODEL_VERSION = 3
"""Version of the MuJoCo port (``sim/mujoco/``): how the description is built in MuJoCo and stepped there.

On top of :data:`PHYSICS_VERSION` (the description both engines share), MuJoCo trial logs carry it, so that a
change to the port reruns MuJoCo's trials instead of reusing them. Bump it in the commit that changes any
MuJoCo rollout on purpose.

History:
    1. The first port: the discrete integrator, the force-limited wrist servo, PyBullet's contact rules as pairs.
    2. MuJoCo's libccd collider instead of its native one (wrong normals on a box edge against a cylinder).
    3. Bullet's soft-contact law on the soft pairs (the regulariser 1/(h·E) and the reference of its implicit
       spring–damper, set from MuJoCo's inverse weights) and the elliptic cone with stiff friction rows
       (``impratio`` 100) instead of the pyramid.
"""
