"""Rotations in Bullet's own arithmetic, for code above the engine boundary, without PyBullet.

The hand's start pose and the object's tilt have been computed with PyBullet's math functions since physics
version 1; other formulas would move PyBullet's rollouts by their last bits. These functions repeat
PyBullet's operations in the same order and precision, so both engines get those bits without importing
PyBullet: ``getQuaternionFromEuler`` and ``getMatrixFromQuaternion`` work in double precision,
``multiplyTransforms`` in single precision (Bullet3's ``b3Transform`` uses ``float``). A test compares them
with PyBullet's on random inputs, bit for bit (``tests/test_transforms.py``).

Quaternions are (x, y, z, w), angles rad, matrices 3×3 row-major.
"""

from __future__ import annotations

import math

import numpy as np

_F = np.float32  # b3Scalar


def quaternion_from_euler(rpy) -> tuple[float, float, float, float]:
    """Quaternion of roll, pitch, yaw (rad; extrinsic x, then y, then z), normalized as PyBullet does."""
    roll, pitch, yaw = (float(a) for a in rpy)
    phi, the, psi = roll / 2.0, pitch / 2.0, yaw / 2.0
    sr, cr, sp, cp, sy, cy = math.sin(phi), math.cos(phi), math.sin(the), math.cos(the), math.sin(psi), \
        math.cos(psi)
    q = (sr * cp * cy - cr * sp * sy,
         cr * sp * cy + sr * cp * sy,
         cr * cp * sy - sr * sp * cy,
         cr * cp * cy + sr * sp * sy)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm


def _rotation_rows(q, one, two):
    """Bullet's ``Matrix3x3::setRotation``: the rows of the rotation of ``q``, in the scalar type of ``one``."""
    x, y, z, w = q
    s = two / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    return ((one - (yy + zz), xy - wz, xz + wy),
            (xy + wz, one - (xx + zz), yz - wx),
            (xz - wy, yz + wx, one - (xx + yy)))


def matrix_from_quaternion(q) -> np.ndarray:
    """3×3 rotation matrix of a quaternion (PyBullet's ``getMatrixFromQuaternion``, double precision)."""
    rows = _rotation_rows(tuple(float(v) for v in q), 1.0, 2.0)
    return np.array(rows, dtype=float)


def multiply_quaternions(a, b) -> tuple[float, float, float, float]:
    """The rotation ``a`` then ``b`` in ``a``'s frame, ``a ⊗ b``: PyBullet's ``multiplyTransforms`` of two
    rotations, which goes through rotation matrices in single precision."""
    ma = _rotation_rows(tuple(_F(v) for v in a), _F(1.0), _F(2.0))
    mb = _rotation_rows(tuple(_F(v) for v in b), _F(1.0), _F(2.0))
    m = [[ma[i][0] * mb[0][j] + ma[i][1] * mb[1][j] + ma[i][2] * mb[2][j] for j in range(3)] for i in range(3)]
    return _quaternion_of(m)


def _quaternion_of(m) -> tuple[float, float, float, float]:
    """Bullet's ``Matrix3x3::getRotation`` in single precision (Shepperd's method, largest diagonal first)."""
    trace = m[0][0] + m[1][1] + m[2][2]
    q = [_F(0.0)] * 4
    if trace > _F(0.0):
        s = np.sqrt(trace + _F(1.0))
        q[3] = s * _F(0.5)
        s = _F(0.5) / s
        q[0] = (m[2][1] - m[1][2]) * s
        q[1] = (m[0][2] - m[2][0]) * s
        q[2] = (m[1][0] - m[0][1]) * s
    else:
        i = (2 if m[1][1] < m[2][2] else 1) if m[0][0] < m[1][1] else (2 if m[0][0] < m[2][2] else 0)
        j, k = (i + 1) % 3, (i + 2) % 3
        s = np.sqrt(m[i][i] - m[j][j] - m[k][k] + _F(1.0))
        q[i] = s * _F(0.5)
        s = _F(0.5) / s
        q[3] = (m[k][j] - m[j][k]) * s
        q[j] = (m[j][i] + m[i][j]) * s
        q[k] = (m[k][i] + m[i][k]) * s
    return float(q[0]), float(q[1]), float(q[2]), float(q[3])
