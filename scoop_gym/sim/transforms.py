"""Rotations in Bullet's own arithmetic, for code above the engine boundary.

The start pose of the hand and the object's tilt were computed with PyBullet's math functions since version 1;
computing them with other formulas would move PyBullet's rollouts by the last bits. These wrappers keep
those bits for both engines. Quaternions are (x, y, z, w), angles rad, matrices 3×3 row-major.
"""

from __future__ import annotations

import numpy as np
import pybullet


def quaternion_from_euler(rpy) -> tuple[float, float, float, float]:
    """Quaternion of roll, pitch, yaw (rad; extrinsic x, then y, then z)."""
    return pybullet.getQuaternionFromEuler(list(rpy))


def multiply_quaternions(a, b) -> tuple[float, float, float, float]:
    """The rotation ``a`` then ``b`` in ``a``'s frame: ``a ⊗ b``."""
    return pybullet.multiplyTransforms([0, 0, 0], list(a), [0, 0, 0], list(b))[1]


def matrix_from_quaternion(q) -> np.ndarray:
    """3×3 rotation matrix of a quaternion."""
    return np.asarray(pybullet.getMatrixFromQuaternion(list(q))).reshape(3, 3)
