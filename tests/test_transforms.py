"""The rotations above the engine boundary repeat PyBullet's arithmetic bit for bit (sim/transforms.py)."""

import numpy as np
import pytest

from scoop_gym.sim import transforms

pybullet = pytest.importorskip("pybullet")  # the reference; transforms.py itself never imports it


def _angles(rng, n):
    rpy = rng.uniform(-7.0, 7.0, size=(n, 3))
    rpy[::4, :2] = 0.0  # yaw only: the start poses' case
    rpy[1::4, rng.integers(3)] = 0.0
    rpy[2::8] = np.round(rpy[2::8] / (np.pi / 2)) * (np.pi / 2)  # right angles: the matrix's other branches
    return rpy.tolist()


def test_quaternion_from_euler_is_pybullets_bit_for_bit():
    for rpy in _angles(np.random.default_rng(0), 20000):
        assert transforms.quaternion_from_euler(rpy) == pybullet.getQuaternionFromEuler(rpy)


def test_matrix_from_quaternion_is_pybullets_bit_for_bit():
    for rpy in _angles(np.random.default_rng(1), 20000):
        q = pybullet.getQuaternionFromEuler(rpy)
        assert tuple(transforms.matrix_from_quaternion(q).ravel().tolist()) == pybullet.getMatrixFromQuaternion(q)


def test_multiply_quaternions_is_pybullets_bit_for_bit():
    rng = np.random.default_rng(2)
    for a, b in zip(_angles(rng, 20000), _angles(rng, 20000), strict=True):
        qa, qb = pybullet.getQuaternionFromEuler(a), pybullet.getQuaternionFromEuler(b)
        expected = pybullet.multiplyTransforms([0, 0, 0], qa, [0, 0, 0], qb)[1]
        assert transforms.multiply_quaternions(qa, qb) == expected
