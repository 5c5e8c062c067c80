"""Grasp matrix, GII and Ferrari–Canny with hand-checkable answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scoop_gym.grasp import (
    QUALITY_METRICS,
    contact_wrenches,
    ferrari_canny,
    gii,
    grasp_matrix,
    grasp_quality,
    min_singular_value,
)

A = 0.05  # contact radius, m
ORIGIN = np.zeros(3)


def octahedron(a: float = A) -> tuple[np.ndarray, np.ndarray]:
    """Six contacts at ±a on each axis, normals pointing into the object (toward the centre)."""
    p = a * np.vstack([np.eye(3), -np.eye(3)])
    return p, -p / a


def triangle(a: float = A) -> tuple[np.ndarray, np.ndarray]:
    """Three contacts on a circle of radius a in the xy plane, 120° apart, normals toward the centre."""
    th = 2 * np.pi * np.arange(3) / 3
    p = a * np.column_stack([np.cos(th), np.sin(th), np.zeros(3)])
    return p, -p / a


def two_pairs(a: float = A, b: float = 0.02) -> tuple[np.ndarray, np.ndarray]:
    """Two antipodal pairs squeezing the faces x = ±a at y = ±b."""
    p = np.array([[a, b, 0], [a, -b, 0], [-a, b, 0], [-a, -b, 0]], dtype=float)
    n = np.array([[-1, 0, 0], [-1, 0, 0], [1, 0, 0], [1, 0, 0]], dtype=float)
    return p, n


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q *= np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


# ---------------------------------------------------------------------------------------------- grasp matrix
def test_grasp_matrix_layout():
    p = np.array([[0.1, 0.2, 0.3], [0.0, -0.1, 0.0]])
    c = np.array([0.0, 0.0, 0.1])
    G = grasp_matrix(p, None, c, 0.5)
    assert G.shape == (6, 6)
    np.testing.assert_array_equal(G[:3, :3], np.eye(3))
    np.testing.assert_array_equal(G[:3, 3:], np.eye(3))
    f = np.array([1.0, -2.0, 0.5])
    # the torque block maps a force to (p − c) × f / L
    np.testing.assert_allclose(G[3:, :3] @ f, np.cross(p[0] - c, f) / 0.5)
    np.testing.assert_allclose(G[3:, 3:] @ f, np.cross(p[1] - c, f) / 0.5)
    assert grasp_matrix(np.zeros((0, 3)), np.zeros((0, 3)), ORIGIN, 1.0).shape == (6, 0)


def test_grasp_matrix_input_errors():
    with pytest.raises(ValueError, match="points"):
        grasp_matrix(np.zeros((2, 2)), None, ORIGIN, 1.0)
    with pytest.raises(ValueError, match="char_length"):
        grasp_matrix(np.zeros((1, 3)), None, ORIGIN, 0.0)
    with pytest.raises(ValueError, match="finite"):
        grasp_matrix(np.array([[np.nan, 0, 0]]), None, ORIGIN, 1.0)
    with pytest.raises(ValueError, match="normals"):
        grasp_matrix(np.zeros((2, 3)), np.zeros((3, 3)), ORIGIN, 1.0)
    with pytest.raises(ValueError, match="center"):
        grasp_matrix(np.zeros((2, 3)), None, np.zeros(2), 1.0)


# ---------------------------------------------------------------------------------------------- GII
def test_gii_zero_for_no_one_two_or_collinear_contacts():
    assert gii(grasp_matrix(np.zeros((0, 3)), None, ORIGIN, A)) == 0.0
    assert min_singular_value(grasp_matrix(np.zeros((0, 3)), None, ORIGIN, A)) == 0.0
    one = np.array([[A, 0, 0]])
    assert gii(grasp_matrix(one, None, ORIGIN, A)) == 0.0  # 3 columns cannot span 6-D
    assert min_singular_value(grasp_matrix(one, None, ORIGIN, A)) == 0.0
    two = np.array([[A, 0, 0], [-A, 0, 0]])  # rank 5: no torque about the line through both contacts
    G2 = grasp_matrix(two, None, ORIGIN, A)
    assert np.linalg.matrix_rank(G2) == 5 and gii(G2) == 0.0
    line = np.column_stack([np.linspace(-A, A, 5), np.zeros(5), np.zeros(5)])
    assert gii(grasp_matrix(line, None, ORIGIN, A)) == 0.0  # any number of collinear contacts: still rank 5


def test_gii_three_non_collinear_contacts_full_rank():
    p, _ = triangle()
    G = grasp_matrix(p, None, ORIGIN, A)
    assert np.linalg.matrix_rank(G) == 6
    assert gii(G) > 0 and min_singular_value(G) > 0


def test_gii_octahedron_closed_form():
    # Σ_i [[I, S_iᵀ], [S_i, S_i S_iᵀ]] with Σ S_i = 0 and S_i S_iᵀ = (|r|² I − r rᵀ)/L² = (a²/L²)(I − e eᵀ)
    # → G Gᵀ = diag(6 I, 4 (a/L)² I): GII = 2 (a/L) / √6, and exactly 1 at L = a √(2/3).
    p, n = octahedron()
    G = grasp_matrix(p, n, ORIGIN, A)
    np.testing.assert_allclose(G @ G.T, np.diag([6, 6, 6, 4, 4, 4]), atol=1e-12)
    assert gii(G) == pytest.approx(2 / math.sqrt(6))
    assert min_singular_value(G) == pytest.approx(2.0)
    assert gii(grasp_matrix(p, n, ORIGIN, A * math.sqrt(2 / 3))) == pytest.approx(1.0)


def test_gii_triangle_closed_form():
    # Σ r rᵀ = (3a²/2) diag(1, 1, 0), so the torque block is
    # a²·diag(3, 3, 3) − (3a²/2)·diag(1, 1, 0) = a² diag(1.5, 1.5, 3)
    p, _ = triangle()
    G = grasp_matrix(p, None, ORIGIN, A)
    np.testing.assert_allclose(G @ G.T, np.diag([3, 3, 3, 1.5, 1.5, 3]), atol=1e-12)
    assert gii(G) == pytest.approx(math.sqrt(1.5 / 3))


def test_gii_unit_scale_translation_rotation_permutation_invariance():
    rng = np.random.default_rng(0)
    p = rng.uniform(-0.05, 0.05, size=(5, 3))
    c = p.mean(axis=0) + 0.003
    ref = gii(grasp_matrix(p, None, c, 0.04))
    assert 0 < ref < 1
    assert gii(grasp_matrix(1000 * p, None, 1000 * c, 40.0)) == pytest.approx(ref, rel=1e-9)  # m → mm
    shift = np.array([0.3, -1.2, 0.7])
    assert gii(grasp_matrix(p + shift, None, c + shift, 0.04)) == pytest.approx(ref, rel=1e-9)
    R = random_rotation(rng)
    assert gii(grasp_matrix(p @ R.T, None, R @ c, 0.04)) == pytest.approx(ref, rel=1e-9)
    perm = rng.permutation(len(p))
    assert gii(grasp_matrix(p[perm], None, c, 0.04)) == pytest.approx(ref, rel=1e-12)


def test_gii_bounds_and_shape_check():
    rng = np.random.default_rng(1)
    for _ in range(50):
        p = rng.normal(size=(rng.integers(3, 8), 3)) * 0.05
        assert 0.0 <= gii(grasp_matrix(p, None, p.mean(0), 0.05)) <= 1.0
    with pytest.raises(ValueError, match="shape"):
        gii(np.zeros((3, 6)))


# ---------------------------------------------------------------------------------------------- Ferrari–Canny
def test_contact_wrenches_unit_normal_force_and_cone():
    p, n = two_pairs()
    mu = 0.4
    W = contact_wrenches(p, n, ORIGIN, A, mu, n_edges=6)
    assert W.shape == (24, 6)
    f = W[:, :3]
    normal_comp = np.einsum("ij,ij->i", f, np.repeat(n, 6, axis=0))
    np.testing.assert_allclose(normal_comp, 1.0)  # unit normal force on every edge
    tangential = np.linalg.norm(f - normal_comp[:, None] * np.repeat(n, 6, axis=0), axis=1)
    np.testing.assert_allclose(tangential, mu)  # on the cone boundary
    np.testing.assert_allclose(W[:, 3:], np.cross(np.repeat(p, 6, axis=0), f) / A)


def test_ferrari_canny_zero_cases():
    p, n = two_pairs()
    assert ferrari_canny(p[:2], n[:2], ORIGIN, A, 0.5) == 0.0  # both on the same side: cannot push back
    # one antipodal hard-finger pair: rank 5 (no torque about the line through the contacts)
    assert ferrari_canny(p[[0, 2]], n[[0, 2]], ORIGIN, A, 0.5) == 0.0
    assert ferrari_canny(p, n, ORIGIN, A, 0.0) == 0.0  # frictionless parallel pushes cannot resist shear
    po, no = octahedron()
    assert ferrari_canny(po, no, ORIGIN, A, 0.0) == 0.0  # normals through the centre resist no torque
    assert ferrari_canny(np.zeros((0, 3)), np.zeros((0, 3)), ORIGIN, A, 0.5) == 0.0


@pytest.mark.parametrize("grasp", [two_pairs, triangle, octahedron])
def test_ferrari_canny_positive_and_increasing_in_mu(grasp):
    p, n = grasp()
    eps = [ferrari_canny(p, n, ORIGIN, A, mu) for mu in (0.2, 0.5, 0.8)]
    assert eps[0] > 0
    assert eps[0] < eps[1] < eps[2]


def test_ferrari_canny_is_the_inscribed_radius():
    # ε must not exceed the support function h(u) = max_i w_i·u of the wrench hull in any direction u
    p, n = triangle()
    eps = ferrari_canny(p, n, ORIGIN, A, 0.5)
    W = contact_wrenches(p, n, ORIGIN, A, 0.5)
    u = np.random.default_rng(2).normal(size=(20000, 6))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    h = (u @ W.T).max(axis=1)
    assert eps <= h.min() + 1e-9
    assert h.min() < 1.5 * eps  # and random directions come close to it


def test_ferrari_canny_invariances():
    p, n = triangle()
    ref = ferrari_canny(p, n, ORIGIN, A, 0.5)
    assert ferrari_canny(1000 * p, n, ORIGIN, 1000 * A, 0.5) == pytest.approx(ref, rel=1e-6)
    perm = [2, 0, 1]
    assert ferrari_canny(p[perm], n[perm], ORIGIN, A, 0.5) == pytest.approx(ref, rel=1e-6)
    assert ferrari_canny(p, 3.0 * n, ORIGIN, A, 0.5) == pytest.approx(ref, rel=1e-9)  # normals are normalized


def test_ferrari_canny_input_errors():
    p, n = triangle()
    with pytest.raises(ValueError, match="mu"):
        ferrari_canny(p, n, ORIGIN, A, -0.1)
    with pytest.raises(ValueError, match="n_edges"):
        ferrari_canny(p, n, ORIGIN, A, 0.5, n_edges=2)
    with pytest.raises(ValueError, match="normals"):
        ferrari_canny(p, np.zeros_like(n), ORIGIN, A, 0.5)


def test_grasp_quality_dispatch():
    p, n = octahedron()
    assert set(QUALITY_METRICS) == {"gii", "min_singular_value", "ferrari_canny"}
    assert grasp_quality("gii", p, n, ORIGIN, A) == pytest.approx(2 / math.sqrt(6))
    assert grasp_quality("ferrari_canny", p, n, ORIGIN, A, mu=0.5) == pytest.approx(
        ferrari_canny(p, n, ORIGIN, A, 0.5)
    )
    with pytest.raises(ValueError, match="gii"):
        grasp_quality("volume", p, n, ORIGIN, A)
