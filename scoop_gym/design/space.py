"""The design vector of the optimizer, ``x = [δx, δy, l, w, γs, γh]`` (SPEC §2), and its unit cube.

The first five entries are the printed scoop (:class:`ScoopDesign`, ``DESIGN_BOUNDS``); γh,
the hand's rotation about the object's vertical, is a control variable of the grasp in
``[-π, π)``. Optimizers work in the unit cube ``[0, 1]^6``; ``ScoopDesign-v0`` in ``[-1, 1]^6``.
"""

from __future__ import annotations

import math

import numpy as np

from scoop_gym.design.scoop import DESIGN_BOUNDS, DESIGN_FIELDS, ScoopDesign

SPACE_FIELDS: tuple[str, ...] = (*DESIGN_FIELDS, "gamma_h")
GAMMA_H_BOUNDS = (-math.pi, math.pi)
SPACE_LOW = np.array([DESIGN_BOUNDS[f][0] for f in DESIGN_FIELDS] + [GAMMA_H_BOUNDS[0]])
SPACE_HIGH = np.array([DESIGN_BOUNDS[f][1] for f in DESIGN_FIELDS] + [GAMMA_H_BOUNDS[1]])
SPACE_DIM = len(SPACE_FIELDS)


def from_unit_cube(u: np.ndarray) -> np.ndarray:
    """Design vectors (..., 6) in SI (m, rad) from points of ``[0, 1]^6`` (values are clipped into it)."""
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    if u.shape[-1] != SPACE_DIM:
        raise ValueError(f"design points must have {SPACE_DIM} entries {list(SPACE_FIELDS)}, got shape {u.shape}")
    return SPACE_LOW + u * (SPACE_HIGH - SPACE_LOW)


def to_unit_cube(x: np.ndarray) -> np.ndarray:
    """Inverse of :func:`from_unit_cube` (γh wrapped into ``[-π, π)`` first)."""
    x = np.array(x, dtype=float)
    if x.shape[-1] != SPACE_DIM:
        raise ValueError(f"design vectors must have {SPACE_DIM} entries {list(SPACE_FIELDS)}, got shape {x.shape}")
    x[..., 5] = np.mod(x[..., 5] + math.pi, 2 * math.pi) - math.pi
    return (x - SPACE_LOW) / (SPACE_HIGH - SPACE_LOW)


def scoop_of(x: np.ndarray, name: str | None = None) -> ScoopDesign:
    """The printed part of a design vector (its first five entries) as a :class:`ScoopDesign`."""
    return ScoopDesign.from_vector(np.asarray(x, dtype=float)[:5], name=name)
