"""The engine boundary: every call into PyBullet or MuJoCo made on the envs' behalf.

- :mod:`~scoop_gym.sim.world`: the :class:`World` and :class:`Hand` interfaces and the :class:`ContactReading`.
- :mod:`~scoop_gym.sim.settings`: :class:`SolverSettings` and :data:`PHYSICS_VERSION`, for both engines.
- :mod:`~scoop_gym.sim.bullet`: the PyBullet world (the default engine).
- :mod:`~scoop_gym.sim.mujoco`: the MuJoCo world (``pip install 'scoop_gym[mujoco]'``).
- :mod:`~scoop_gym.sim.transforms`: rotations in Bullet's arithmetic, for code above the boundary.
"""

from __future__ import annotations

ENGINES = ("pybullet", "mujoco")
"""The engines a world can run on; the first is the default (the design card's)."""

DEFAULT_ENGINE = ENGINES[0]


def check_engine(engine) -> str:
    """``engine`` as a known engine name (case-insensitive); a ValueError names the choices."""
    name = engine.lower() if isinstance(engine, str) else engine
    if name not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(map(repr, ENGINES))}, got {engine!r}")
    if name == "mujoco":
        try:
            import scoop_gym.sim.mujoco  # noqa: F401
        except ImportError as error:
            raise ImportError("engine='mujoco' needs MuJoCo: pip install 'scoop_gym[mujoco]'") from error
    return name


def make_world(engine: str = DEFAULT_ENGINE, gui: bool = False, settings=None):
    """A new, empty :class:`~scoop_gym.sim.world.World` of ``engine``.

    Args:
        engine: ``"pybullet"`` or ``"mujoco"``.
        gui: a PyBullet GUI window (``render_mode="human"``); the MuJoCo world renders off-screen only.
        settings: :class:`~scoop_gym.sim.settings.SolverSettings` (None: the defaults).
    """
    engine = check_engine(engine)
    if engine == "pybullet":
        from scoop_gym.sim.bullet import Sim

        return Sim(gui=gui, settings=settings)
    from scoop_gym.sim.mujoco import MujocoWorld

    return MujocoWorld(gui=gui, settings=settings)
