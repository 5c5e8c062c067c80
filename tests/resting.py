"""One rest check for objects on the table, shared by the object and physics tests.

The object is placed as ``ScoopGrasp-v0`` places it (table, wall, object: ``scene.draw_layout``, then the world's
``add_scene``, without randomization), with no hand, and the physics runs at the default solver settings.
"""

from __future__ import annotations

import numpy as np

from scoop_gym.objects import ObjectSpec


def rest_drift(obj: ObjectSpec, seconds: float = 5.0, wall_angle: float = 0.4, gap: float = 0.02) -> float:
    """Largest distance the object's centre of mass moves from its spawn point over ``seconds`` at rest, m.

    Tunnelling into the table, jitter and creep along it all show up as drift.
    """
    from scoop_gym.scene.scene import Randomization, draw_layout
    from scoop_gym.sim.bullet import BulletWorld

    sim = BulletWorld()
    try:
        sim.add_scene(obj, draw_layout(obj, wall_angle, gap, np.random.default_rng(0), Randomization.none()))
        start = np.asarray(sim.get_base_pose("object")[0])
        drift = 0.0
        for _ in range(round(seconds / sim.settings.time_step)):
            sim.step()
            drift = max(drift, float(np.linalg.norm(np.asarray(sim.get_base_pose("object")[0]) - start)))
        return drift
    finally:
        sim.close()
