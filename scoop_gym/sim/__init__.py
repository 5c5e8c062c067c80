"""The engine boundary: every call into PyBullet or MuJoCo made on the envs' behalf, one package per engine.

- :mod:`~scoop_gym.sim.world`: the :class:`World` and :class:`Hand` interfaces (the hand's tendon drive, hold and
  wrist glide written once) and the :class:`ContactReading`.
- :mod:`~scoop_gym.sim.settings`: :class:`SolverSettings` and :data:`PHYSICS_VERSION`, for both engines.
- :mod:`~scoop_gym.sim.bullet`: the PyBullet engine, ``BulletWorld`` and ``BulletHand`` (the default).
- :mod:`~scoop_gym.sim.mujoco`: the MuJoCo engine, ``MujocoWorld`` and ``MujocoHand``
  (``pip install 'scoop_gym[mujoco]'``).
- :mod:`~scoop_gym.sim.transforms`: rotations in Bullet's arithmetic, without PyBullet, for code above the boundary.

Nothing outside ``sim/bullet/`` imports PyBullet and nothing outside ``sim/mujoco/`` imports MuJoCo
(``tests/test_layout.py``), so either engine runs without the other installed.
"""

from __future__ import annotations

import contextlib

ENGINES = ("pybullet", "mujoco")
"""The engines a world can run on; the first is the default (the design card's)."""

DEFAULT_ENGINE = ENGINES[0]

_ENGINE_MODULES = {"pybullet": ("pybullet", "pybullet_utils"), "mujoco": ("mujoco",)}
_INSTALL_HINTS = {"pybullet": "PyBullet: pip install pybullet", "mujoco": "MuJoCo: pip install 'scoop_gym[mujoco]'"}


def check_engine(engine) -> str:
    """``engine`` as a known engine name (case-insensitive); a ValueError names the choices."""
    name = engine.lower() if isinstance(engine, str) else engine
    if name not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(map(repr, ENGINES))}, got {engine!r}")
    try:
        if name == "mujoco":
            import scoop_gym.sim.mujoco  # noqa: F401
        else:
            import scoop_gym.sim.bullet  # noqa: F401
    except ModuleNotFoundError as error:
        if error.name not in _ENGINE_MODULES[name]:
            raise
        raise ImportError(f"engine={name!r} needs {_INSTALL_HINTS[name]}") from error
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
        from scoop_gym.sim.bullet import BulletWorld

        return BulletWorld(gui=gui, settings=settings)
    from scoop_gym.sim.mujoco import MujocoWorld

    return MujocoWorld(gui=gui, settings=settings)


@contextlib.contextmanager
def timed_physics(engine: str, clock: list[float]):
    """Add the seconds ``engine``'s raw physics steps take (``stepSimulation``, ``mj_step``) to ``clock[0]``.

    For benchmarks: a trial's time over its raw physics. Worlds bind their step function when they are built or
    reset, so only worlds reset inside the block are timed, and the wrapper costs a little per step: time the
    trials themselves outside the block.
    """
    engine = check_engine(engine)
    if engine == "pybullet":
        from scoop_gym.sim.bullet.client import pybullet as module

        name = "stepSimulation"
    else:
        from scoop_gym.sim.mujoco.world import mujoco as module

        name = "mj_step"
    raw = getattr(module, name)
    setattr(module, name, _timed(raw, clock))
    try:
        yield clock
    finally:
        setattr(module, name, raw)


def _timed(fn, clock: list[float]):
    """``fn`` adding its run time to ``clock[0]``."""
    import time

    now = time.perf_counter

    def timed(*args, **kwargs):
        t0 = now()
        try:
            return fn(*args, **kwargs)
        finally:
            clock[0] += now() - t0
    return timed
