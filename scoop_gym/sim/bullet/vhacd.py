"""PyBullet's V-HACD, the convex decomposition of concave objects (``objects/decomposition.py`` caches it)."""

from __future__ import annotations

import os
from typing import Any

from scoop_gym.sim.bullet.client import pybullet, quiet_output


def vhacd(source: str | os.PathLike, target: str | os.PathLike, log: str | os.PathLike, **params: Any) -> None:
    """Decompose the OBJ mesh ``source`` into convex parts written to the OBJ ``target``.

    V-HACD needs no physics client; it prints its progress from C, kept off standard output.

    Args:
        source: the mesh, an OBJ file.
        target: the parts, an OBJ file with one object per part.
        log: V-HACD's log file.
        params: V-HACD's settings (``objects.decomposition.VHACD_PARAMS``).
    """
    with quiet_output():
        pybullet.vhacd(str(source), str(target), str(log), **params)
