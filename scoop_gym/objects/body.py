"""What an object's body is, on either engine: its inertial frame, contact friction lengths and colour.

The engines build bodies from these (``sim/bullet/bodies.py``, ``sim/mujoco/model.py``). A body's base frame is
the object's resting frame: z up, lowest point at z = 0, footprint centred.
"""

from __future__ import annotations

import zlib

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

from scoop_gym.objects import geometry
from scoop_gym.objects.spec import ObjectSpec

ROLLING_FRICTION = 1e-4
"""Rolling friction coefficient, m (small: a ball on a table slows down, but still rolls)."""

SPINNING_FRICTION = 1e-3
"""Spinning (torsional) friction coefficient, m (small; damps spinning about the contact normal)."""

_PALETTE = (  # muted colours, picked per object name so that renders are stable
    (0.85, 0.33, 0.10, 1.0),
    (0.93, 0.69, 0.13, 1.0),
    (0.47, 0.67, 0.19, 1.0),
    (0.30, 0.75, 0.93, 1.0),
    (0.00, 0.45, 0.74, 1.0),
    (0.49, 0.18, 0.56, 1.0),
    (0.64, 0.08, 0.18, 1.0),
    (0.60, 0.60, 0.60, 1.0),
    (0.80, 0.55, 0.40, 1.0),
    (0.25, 0.55, 0.45, 1.0),
)


def object_mesh(spec: ObjectSpec) -> trimesh.Trimesh:
    """A new triangle mesh of ``spec`` in its resting frame, m (free to modify)."""
    return geometry.shape_mesh(spec.shape, spec.params).copy()


def object_rgba(spec: ObjectSpec) -> tuple[float, float, float, float]:
    """The object's colour (RGBA), picked by its name so that renders are stable."""
    return _PALETTE[zlib.crc32(spec.name.encode()) % len(_PALETTE)]


def principal_inertia(tensor: np.ndarray) -> tuple[list[float], list[float]]:
    """Principal moments (kg·m²) and the quaternion (xyzw) of the principal axes in the resting frame."""
    moments, axes = np.linalg.eigh(np.asarray(tensor, dtype=float))
    if np.allclose(tensor, np.diag(np.diag(tensor)), atol=1e-6 * float(np.abs(tensor).max())):
        return np.diag(tensor).tolist(), [0.0, 0.0, 0.0, 1.0]  # already principal: keep the frame's axes
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return np.clip(moments, 1e-12, None).tolist(), Rotation.from_matrix(axes).as_quat().tolist()
