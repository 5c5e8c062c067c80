"""The PyBullet engine (``engine="pybullet"``, the default): every call into PyBullet that scoop_gym makes.

- :mod:`~scoop_gym.sim.bullet.client`: PyBullet imported quietly, and a world's own client.
- :mod:`~scoop_gym.sim.bullet.world`: :class:`BulletWorld`, the engine boundary (:class:`~scoop_gym.sim.world.World`).
- :mod:`~scoop_gym.sim.bullet.hand`: :class:`BulletHand`, the hand's multibody, finger drives and wrist.
- :mod:`~scoop_gym.sim.bullet.bodies`: the table, the wall and objects from their specs.
- :mod:`~scoop_gym.sim.bullet.camera`: a depth capture with TinyRenderer.
- :mod:`~scoop_gym.sim.bullet.vhacd`: V-HACD, the convex decomposition of concave objects.
"""

from scoop_gym.sim.bullet.hand import BulletHand
from scoop_gym.sim.bullet.world import BulletWorld

__all__ = ["BulletHand", "BulletWorld"]
