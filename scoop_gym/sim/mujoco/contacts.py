"""Contact parameters of the MuJoCo world: PyBullet's combination rules, so that one description feeds both.

Every collision of the scene is an explicit MuJoCo ``pair`` (no geom collides through contype/conaffinity), so
that each pair gets the coefficients PyBullet would give it (docs/engines.md):

- sliding friction: the product of the two surfaces' coefficients (``btManifoldResult``'s rule; MuJoCo alone
  would take the larger);
- torsional and rolling friction, lengths in m: ``r_a·μ_b + r_b·μ_a`` (Bullet's rolling/spinning rule);
- compliance: a surface with a contact stiffness K (N/m) and damping C (N·s/m) — the soft pads, the scoop
  plate — gives the pair a spring K (in series with the other surface's, if any) and the dampers' sum, as
  PyBullet does. MuJoCo's soft constraints are stated per unit of the constraint's effective mass m, and with
  an impedance d the penetration under a steady load F is r = (1 − d)/d · F/(m·k) (MuJoCo's ``a1 + d·(b·v +
  k·r) = (1 − d)·a0``, at rest). So the pair gets the direct form ``solref = (−k, −b)`` with
  ``k = K·(1 − d)/(d·m)`` and ``b = C·(1 − d)/(d·m)``, impedance d = :data:`SOFT_IMPEDANCE`, and m the mass of
  the soft surface's link (a finger phalanx, the plate, the palm): the lighter side of every such contact,
  hence the one that sets its effective mass. Then a pad pressed with F would sink F/K, as in PyBullet — but
  MuJoCo scales R with its own diagonal estimate of the row's inverse mass, which under the discrete integrator
  (model.new_spec) is the effective metric's, dampers included: the soft contacts come out far stiffer than K
  (10⁵–10⁷ N/m at 360 Hz), an open deviation (docs/engines.md, "What is still different"). Rigid pairs
  take MuJoCo's defaults at the stiffest stable time constant, two physics steps.

Hand links never collide with each other, as in PyBullet's multibodies.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Surface:
    """A geom's contact properties and what it belongs to.

    Attributes:
        geom: the geom's name in the spec.
        owner: ``"hand"``, ``"object"``, ``"table"`` or ``"wall"``.
        friction: sliding friction coefficient (a multiplier, PyBullet's ``lateralFriction``).
        spinning: torsional friction length, m.
        rolling: rolling friction length, m.
        stiffness: contact stiffness, N/m, or None for a rigid surface.
        damping: contact damping, N·s/m (with ``stiffness``).
        plate: the scoop plate.
        mass: the mass of the surface's body, kg (for a soft surface's constraint scaling).
        margin: how far the surface stands off its geometry, m: the convex parts of concave objects were
            shrunk by Bullet's collision margin, which Bullet adds back (``objects.decomposition.clip_hull``);
            a MuJoCo pair with this margin rests at the same distance.
    """

    geom: str
    owner: str
    friction: float
    spinning: float = 0.0
    rolling: float = 0.0
    stiffness: float | None = None
    damping: float = 0.0
    plate: bool = False
    mass: float = 0.0
    margin: float = 0.0


SOFT_IMPEDANCE = 0.9
"""MuJoCo's impedance d of the soft pairs (``solimp`` with d_min = d_max): MuJoCo's default range starts there."""

RIGID_SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
"""MuJoCo's default impedance, for rigid pairs."""


BULLET_DEFAULT_DAMPING = 0.1
"""N·s/m: Bullet's contact damping of a surface that sets none, which it adds to the other's."""


def pair_parameters(a: Surface, b: Surface, time_step: float) -> dict:
    """``friction``, ``condim``, ``solref`` and ``solimp`` of the MuJoCo pair ``a``–``b``.

    Args:
        a, b: the two surfaces.
        time_step: the physics step, s.
    """
    mu = a.friction * b.friction
    spin = a.spinning * b.friction + b.spinning * a.friction
    roll = a.rolling * b.friction + b.rolling * a.friction
    soft = [s for s in (a, b) if s.stiffness is not None]
    if soft:
        stiffness = 1.0 / sum(1.0 / s.stiffness for s in soft)
        damping = sum(s.damping if s.stiffness is not None else BULLET_DEFAULT_DAMPING for s in (a, b))
        d = SOFT_IMPEDANCE
        scale = (1.0 - d) / (d * min(s.mass for s in soft))
        solref = [-stiffness * scale, -damping * scale]
        solimp = [d, d, 0.001, 0.5, 2.0]
    else:
        solref, solimp = [2.0 * time_step, 1.0], list(RIGID_SOLIMP)
    condim = 6 if (spin > 0.0 or roll > 0.0) else 3
    return {"friction": [mu, mu, spin, roll, roll], "condim": condim, "solref": solref, "solimp": solimp,
            "margin": a.margin + b.margin}
