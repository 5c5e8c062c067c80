"""Grasp matrix, GII, Ferrari–Canny and the force margin with hand-checkable answers; push-only contacts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from scoop_gym.grasp import (
    QUALITY_METRICS,
    GraspContext,
    can_hold,
    contact_wrenches,
    ferrari_canny,
    force_margin,
    gii,
    grasp_matrix,
    grasp_quality,
    min_singular_value,
    push_capable,
)
from scoop_gym.grasp.quality import LIFT_ACCELERATION, STANDARD_GRAVITY, cross3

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
    assert set(QUALITY_METRICS) == {"gii", "min_singular_value", "ferrari_canny", "force_margin"}
    assert grasp_quality("gii", p, n, ORIGIN, A) == pytest.approx(2 / math.sqrt(6))
    assert grasp_quality("ferrari_canny", p, n, ORIGIN, A, mu=0.5) == pytest.approx(
        ferrari_canny(p, n, ORIGIN, A, 0.5)
    )
    with pytest.raises(ValueError, match="gii"):
        grasp_quality("volume", p, n, ORIGIN, A)


# ---------------------------------------------------------------------------------------------- push-only, force-aware
def pinch(a: float = 0.03) -> tuple[np.ndarray, np.ndarray]:
    """Two fingers squeezing x = ±a at the height of the centre of mass, normals toward each other."""
    return np.array([[a, 0, 0], [-a, 0, 0]], dtype=float), np.array([[-1, 0, 0], [1, 0, 0]], dtype=float)


def pinch_context(mass: float, mu: float = 0.6, torque: float = 0.3, lever: float = 0.02) -> GraspContext:
    """Each finger on its own joint: torque limit ``torque`` (N·m) over a ``lever`` (m) moment arm."""
    return GraspContext(mass, [mu, mu], np.diag([lever, lever]), [torque, torque], ("left", "right"))


def pinch_margin_by_hand(mass: float, mu: float, torque: float, lever: float) -> float:
    """ρ of :func:`pinch` worked out on paper.

    Each finger carries half the load upward, T = m (g + a) / 2, as friction along +z, and presses with N ≤ F =
    τ/ℓ. The cone is the inscribed octagon with an edge along +z (the upward tangent): its two facets beside that
    edge stand at μ cos(π/8) f_n − cos(π/8) T, over √(1 + μ² cos²(π/8)) from the force. The margin to the force
    limit is F − N. The best N makes the two equal: d = cos(π/8) (μ N − T) / s = F − N, s = √(1 + μ² cos²(π/8)).
    """
    c = math.cos(math.pi / 8)
    s = math.sqrt(1 + (mu * c) ** 2)
    T = mass * (STANDARD_GRAVITY + LIFT_ACCELERATION) / 2
    F = torque / lever
    N = (F + c * T / s) / (1 + c * mu / s)
    return max(F - N, 0.0) / (mass * STANDARD_GRAVITY)


def test_force_margin_of_a_pinch_matches_the_hand_computation():
    p, n = pinch()
    for mass, mu in ((0.2, 0.6), (0.5, 0.9), (1.0, 1.2)):
        expected = pinch_margin_by_hand(mass, mu, 0.3, 0.02)
        assert expected > 0
        got = force_margin(p, n, ORIGIN, 0.03, pinch_context(mass, mu))
        assert got == pytest.approx(expected, rel=1e-9)
    # The same through QUALITY_METRICS, and independent of the torque scale L.
    ctx = pinch_context(0.2)
    rho = force_margin(p, n, ORIGIN, 0.03, ctx)
    assert QUALITY_METRICS["force_margin"](p, n, ORIGIN, 0.5, context=ctx) == pytest.approx(rho / (1 + rho), rel=1e-9)


def test_force_margin_falls_with_mass_and_is_zero_when_the_fingers_cannot_hold_the_weight():
    p, n = pinch()
    margins = [force_margin(p, n, ORIGIN, 0.03, pinch_context(m)) for m in (0.05, 0.1, 0.2, 0.4, 0.8)]
    assert all(a > b for a, b in zip(margins, margins[1:], strict=False))
    # Friction μ F = 0.6 × 15 N = 9 N per finger holds T = m (g + a) / 2 up to m = 1.66 kg.
    heaviest = 2 * 0.6 * 15.0 / (STANDARD_GRAVITY + LIFT_ACCELERATION)
    assert force_margin(p, n, ORIGIN, 0.03, pinch_context(0.98 * heaviest)) > 0
    assert force_margin(p, n, ORIGIN, 0.03, pinch_context(1.02 * heaviest)) == 0.0
    assert force_margin(p, n, ORIGIN, 0.03, pinch_context(0.2, torque=0.0)) == 0.0  # drives that cannot push
    assert force_margin(p, n, ORIGIN, 0.03, pinch_context(0.2, mu=0.0)) == 0.0  # frictionless: nothing lifts it


def test_contacts_push_never_pull():
    # Opposing normals squeeze; normals pointing away from each other (out of the object) could only pull.
    p, n = two_pairs()
    ctx = GraspContext(0.2, np.full(4, 0.6), np.eye(4) * 0.02, np.full(4, 0.3))
    for metric in ("gii", "min_singular_value", "ferrari_canny", "force_margin"):
        assert grasp_quality(metric, p, n, ORIGIN, A, mu=0.6, context=ctx) > 0, metric
        assert grasp_quality(metric, p, -n, ORIGIN, A, mu=0.6, context=ctx) == 0.0, metric
    assert push_capable(p, n, ORIGIN).all() and not push_capable(p, -n, ORIGIN).any()
    p2, n2 = pinch()
    assert force_margin(p2, n2, ORIGIN, A, pinch_context(0.2)) > 0
    assert force_margin(p2, -n2, ORIGIN, A, pinch_context(0.2)) == 0.0


def test_geometric_indices_are_zero_where_pushes_cannot_hold_the_object():
    # Three fingers on the top face pressing down: a full-rank grasp matrix (GII > 0 for hard fingers that may
    # pull), but pushes cannot lift the object. From below, the same contacts carry it.
    th = 2 * np.pi * np.arange(3) / 3
    top = np.column_stack([A * np.cos(th), A * np.sin(th), np.full(3, A)])
    down = np.tile([0.0, 0.0, -1.0], (3, 1))
    assert gii(grasp_matrix(top, down, ORIGIN, A)) > 0
    assert not can_hold(top, down, ORIGIN, A, mu=0.5)
    assert QUALITY_METRICS["gii"](top, down, ORIGIN, A) == 0.0
    assert QUALITY_METRICS["min_singular_value"](top, down, ORIGIN, A) == 0.0
    bottom = top * [1, 1, -1]
    assert can_hold(bottom, -down, ORIGIN, A, mu=0.5)
    assert QUALITY_METRICS["gii"](bottom, -down, ORIGIN, A) == pytest.approx(gii(grasp_matrix(bottom, None, ORIGIN, A)))
    # A frictionless pinch squeezes but cannot lift; with friction it can.
    p, n = two_pairs()
    assert not can_hold(p, n, ORIGIN, A, mu=0.0) and can_hold(p, n, ORIGIN, A, mu=0.3)
    assert QUALITY_METRICS["gii"](p, n, ORIGIN, A, mu=0.0) == 0.0


def _reference_margin(p, n, c, L, ctx, limited=True):
    """The force margin as written in force_margin's docstring, solved by HiGHS: local force coordinates, every
    facet of every cone and every drive as an inequality (no pruning), max d. Not ``limited``: whether any
    push-only forces hold the object (d = 0, no drives), None where none do."""
    from scipy.optimize import linprog

    from scoop_gym.grasp.quality import CONE_FACETS, _load_tangents, _skew

    keep = push_capable(p, n, c)
    p, n, ctx = p[keep], n[keep], ctx.subset(keep)
    k = len(p)
    t1, t2 = _load_tangents(n)
    basis = np.stack([n, t1, t2], axis=-1)
    A_eq = np.zeros((6, 3 * k + 1))
    A_eq[:3, :-1] = basis.transpose(1, 0, 2).reshape(3, 3 * k)
    A_eq[3:, :-1] = (_skew(p - c) @ basis / L).transpose(1, 0, 2).reshape(3, 3 * k)
    b_eq = np.array([0, 0, 1 + ctx.lift_acceleration / STANDARD_GRAVITY, 0, 0, 0])
    phi = (2 * np.arange(CONE_FACETS) + 1) * np.pi / CONE_FACETS
    mu_c = ctx.mu * math.cos(math.pi / CONE_FACETS)
    rows = []
    for i in range(k):
        for j in range(CONE_FACETS):
            r = np.zeros(3 * k + 1)
            r[3 * i], r[3 * i + 1], r[3 * i + 2], r[-1] = -mu_c[i], math.cos(phi[j]), math.sin(phi[j]), math.sqrt(
                1 + mu_c[i] ** 2)
            rows.append(r)
    drives = np.zeros((len(ctx.torque_limits) if limited else 0, 3 * k + 1))
    drives[:, 0:3 * k:3] = ctx.levers[:len(drives)]
    drives[:, -1] = ctx.levers[:len(drives)].sum(axis=1)
    A_ub = np.vstack([rows, drives])
    b_ub = np.r_[np.zeros(len(rows)), ctx.torque_limits[:len(drives)] / ctx.weight]
    cost = np.zeros(3 * k + 1)
    cost[-1] = -1 if limited else 0
    res = linprog(cost, A_ub=A_ub, b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, method="highs",
                  bounds=[(0, None), (None, None), (None, None)] * k + [(0, None if limited else 0)])
    assert res.status in (0, 2), res.message
    if not limited:
        return None if res.status == 2 else 0.0
    return 0.0 if res.status == 2 else float(res.x[-1])


def test_force_margin_solver_agrees_with_highs_on_random_grasps():
    # Random contacts on a box's faces (inward normals), random friction, masses and drives shared by contacts.
    rng = np.random.default_rng(5)
    half = np.array([0.03, 0.02, 0.04])
    checked = positive = 0
    for _ in range(150):
        k = int(rng.integers(2, 8))
        axis, side = rng.integers(0, 3, k), rng.choice([-1.0, 1.0], k)
        p = rng.uniform(-half, half, (k, 3))
        p[np.arange(k), axis] = side * half[axis]
        n = np.zeros((k, 3))
        n[np.arange(k), axis] = -side
        g = int(rng.integers(1, 5))
        levers = rng.uniform(0.005, 0.06, (g, k)) * (rng.random((g, k)) < 0.6)
        ctx = GraspContext(float(rng.uniform(0.02, 1.0)), rng.uniform(0.2, 1.5, k), levers,
                           rng.uniform(0.0, 0.6, g))
        if not np.any(levers > 0):
            continue
        got = force_margin(p, n, ORIGIN, 0.05, ctx)
        assert got == pytest.approx(_reference_margin(p, n, ORIGIN, 0.05, ctx), rel=1e-7, abs=1e-9)
        holds = can_hold(p, n, ORIGIN, 0.05, context=ctx)
        assert holds == (_reference_margin(p, n, ORIGIN, 0.05, ctx, limited=False) is not None)
        assert holds or got == 0.0
        checked += 1
        positive += got > 0
    assert checked > 100 and 20 < positive < checked  # both outcomes exercised


def test_small_simplex_agrees_with_highs():
    from scipy.optimize import linprog

    from scoop_gym.grasp import lp

    rng = np.random.default_rng(2)
    outcomes = set()
    for _ in range(200):
        m, n = int(rng.integers(2, 9)), int(rng.integers(3, 30))
        A = rng.normal(size=(m, n))
        b = A @ (rng.random(n) * (rng.random(n) < 0.5)) if rng.random() < 0.7 else rng.normal(size=m)
        A = np.vstack([A, np.ones((1, n))])  # Σ x ≤ 1 through a slack: bounded
        A = np.hstack([A, np.r_[np.zeros(m), 1.0][:, None]])
        b = np.r_[b, max(1.0, float(np.abs(b).sum()))]
        c = rng.normal(size=n + 1)
        ref = linprog(-c, A_eq=A, b_eq=b, bounds=(0, None), method="highs")
        for solve in (lp.maximize, lp.two_phase):
            status, x = solve(c, A, b)
            if ref.status == 2:
                assert status == "infeasible"
            else:
                assert status == "optimal"
                assert c @ x == pytest.approx(-ref.fun, rel=1e-7, abs=1e-9)
                np.testing.assert_allclose(A @ x, b, atol=1e-8)
                assert np.all(x >= -1e-12)
        outcomes.add(ref.status)
    assert outcomes == {0, 2}


def test_grasp_context_checks_its_inputs():
    with pytest.raises(ValueError, match="mass"):
        GraspContext(0.0, [0.5], [[0.01]], [0.3])
    with pytest.raises(ValueError, match="levers"):
        GraspContext(0.1, [0.5, 0.5], [[0.01]], [0.3])
    with pytest.raises(ValueError, match="non-negative"):
        GraspContext(0.1, [0.5], [[-0.01]], [0.3])
    with pytest.raises(ValueError, match="GraspContext"):
        QUALITY_METRICS["force_margin"](*pinch(), ORIGIN, A)
    with pytest.raises(ValueError, match="contacts"):
        force_margin(*pinch(), ORIGIN, A, GraspContext.uniform(3, 0.5))
    with pytest.raises(ValueError, match="unbounded"):
        force_margin(*pinch(), ORIGIN, A, GraspContext.uniform(2, 0.5))


def test_cross3_is_np_cross_to_the_bit():
    # The evaluator's lever arms and tangents use cross3 for speed; its verdicts must not move by a bit.
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=(50, 3)), rng.normal(size=(50, 3))
    for u, v in ((a, b), (a, b[0]), (a[0], b), (a[0], b[0])):
        assert cross3(u, v).shape == np.cross(u, v).shape
        assert cross3(u, v).tobytes() == np.cross(u, v).tobytes()
