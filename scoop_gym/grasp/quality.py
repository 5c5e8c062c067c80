"""Quasi-static grasp quality: grasp matrix, Grasp Isotropy Index, Ferrari–Canny ε-metric.

Conventions:

* Everything is in one frame, the world frame: contact ``points`` (n, 3) in m, inward unit ``normals`` (n, 3)
  that point *into* the object (the direction a finger pushes), and the object reference point ``center`` (3,)
  in m (typically its centre of mass).
* Hard-finger contacts (point contact with friction): each transmits a 3-D force, expressed in world
  coordinates, so contact ``i`` contributes the block ``G_i = [I3; skew(p_i − c) / L]`` (6 × 3), and
  ``G = [G_1 … G_n]`` is 6 × 3n. With world-frame force coordinates the normals do not enter ``G``; they
  matter for friction cones (Ferrari–Canny).
* Torques are divided by a characteristic length ``L`` of the object (m; e.g. its bounding-sphere radius), so
  the wrench ``[f; τ/L]`` has the units of a force and the indices are invariant to the unit of length
  (scale points, centre and ``L`` together and nothing changes).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.spatial import ConvexHull, QhullError

_RANK_RTOL = 1e-9  # singular values below rtol·σmax count as zero (no physical grasp is that ill-conditioned)


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices of vectors ``v`` (..., 3) -> (..., 3, 3), ``skew(a) @ b = a × b``."""
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    o = np.zeros_like(x)
    return np.stack([np.stack([o, -z, y], -1), np.stack([z, o, -x], -1), np.stack([-y, x, o], -1)], -2)


def _check_inputs(
    points: np.ndarray, normals: np.ndarray | None, center: np.ndarray, char_length: float
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, float]:
    p = np.asarray(points, dtype=np.float64)
    if p.size == 0:
        p = p.reshape(0, 3)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"points must have shape (n, 3), got {p.shape}")
    c = np.asarray(center, dtype=np.float64).reshape(-1)
    if c.shape != (3,):
        raise ValueError(f"center must have shape (3,), got {np.shape(center)}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(c))):
        raise ValueError("points and center must be finite")
    L = float(char_length)
    if not (math.isfinite(L) and L > 0):
        raise ValueError(f"char_length must be a positive finite length in m, got {char_length!r}")
    n = None
    if normals is not None:
        n = np.asarray(normals, dtype=np.float64)
        if n.size == 0:
            n = n.reshape(0, 3)
        if n.shape != p.shape:
            raise ValueError(f"normals must have the shape of points {p.shape}, got {n.shape}")
        norms = np.linalg.norm(n, axis=1)
        if not np.all(np.isfinite(norms)) or np.any(norms < 1e-12):
            raise ValueError("normals must be finite and non-zero")
        n = n / norms[:, None]
    return p, n, c, L


def grasp_matrix(
    points: np.ndarray, normals: np.ndarray | None, center: np.ndarray, char_length: float
) -> np.ndarray:
    """Grasp matrix of hard-finger contacts, ``G = [[I3, …], [skew(p_i − c)/L, …]]`` (see module doc).

    Args:
        points: Contact points, (n, 3), world frame, m.
        normals: Inward contact normals, (n, 3), world frame; validated but unused (world-frame force
            coordinates); may be ``None``.
        center: Object reference point (centre of mass), (3,), world frame, m.
        char_length: Characteristic object length ``L`` that scales torques, m.

    Returns:
        ``G``, shape (6, 3n): maps stacked contact forces (world frame, N) to the object wrench ``[f; τ/L]``
        (N).
    """
    p, _, c, L = _check_inputs(points, normals, center, char_length)
    n = len(p)
    blocks = np.empty((n, 6, 3))
    blocks[:, :3, :] = np.eye(3)
    blocks[:, 3:, :] = _skew(p - c) / L
    return blocks.transpose(1, 0, 2).reshape(6, 3 * n)


def _singular_values(G: np.ndarray) -> np.ndarray:
    G = np.asarray(G, dtype=np.float64)
    if G.ndim != 2 or G.shape[0] != 6:
        raise ValueError(f"G must have shape (6, m), got {G.shape}")
    if G.shape[1] == 0:
        return np.zeros(0)
    if not np.all(np.isfinite(G)):
        raise ValueError("G must be finite")
    return np.linalg.svd(G, compute_uv=False)


def min_singular_value(G: np.ndarray) -> float:
    """Smallest of the 6 singular values of ``G`` (N per unit contact force); 0 with fewer than 6 columns."""
    s = _singular_values(G)
    return float(s[5]) if len(s) >= 6 else 0.0


def gii(G: np.ndarray, rtol: float = _RANK_RTOL) -> float:
    """Grasp Isotropy Index ``σmin(G) / σmax(G)`` in [0, 1] (1 isotropic, 0 singular).

    Args:
        G: Grasp matrix, (6, 3n), e.g. from ``grasp_matrix``.
        rtol: Singular values below ``rtol · σmax`` count as zero.

    Returns:
        The index; 0.0 for no contacts or a rank-deficient ``G`` (fewer than 6 independent wrench directions,
        e.g. one contact, or any number of collinear contacts).
    """
    s = _singular_values(G)
    if len(s) < 6 or s[0] <= 0 or s[5] <= rtol * s[0]:
        return 0.0
    return float(s[5] / s[0])


def _tangent_basis(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents (n, 3) orthogonal to unit normals ``n`` (n, 3) and to each other."""
    helper = np.where(np.abs(n[:, [0]]) < 0.9, np.array([1.0, 0, 0]), np.array([0, 1.0, 0]))
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(n, t1)


def contact_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    mu: float,
    n_edges: int = 8,
) -> np.ndarray:
    """Wrenches ``[f; (p − c) × f / L]`` of the linearized friction-cone edges, unit normal force.

    Each cone is approximated by ``n_edges`` edges ``f = n + μ (cos θ_j t1 + sin θ_j t2)``; with ``μ = 0``
    only the normal force is used. Returns shape (n · n_edges, 6) (or (n, 6) when ``μ = 0``).
    """
    p, n, c, L = _check_inputs(points, normals, center, char_length)
    if n is None:
        raise ValueError("normals are required for friction cones")
    if not (math.isfinite(mu) and mu >= 0):
        raise ValueError(f"mu must be a non-negative friction coefficient, got {mu!r}")
    if int(n_edges) != n_edges or n_edges < 3:
        raise ValueError(f"n_edges must be an integer >= 3, got {n_edges!r}")
    if mu == 0:
        forces = n[:, None, :]
    else:
        t1, t2 = _tangent_basis(n)
        th = 2 * np.pi * np.arange(int(n_edges)) / int(n_edges)
        d = np.cos(th)[None, :, None] * t1[:, None, :] + np.sin(th)[None, :, None] * t2[:, None, :]
        forces = n[:, None, :] + mu * d
    r = (p - c)[:, None, :]
    torques = np.cross(np.broadcast_to(r, forces.shape), forces) / L
    return np.concatenate([forces, torques], axis=-1).reshape(-1, 6)


def ferrari_canny(
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    mu: float,
    n_edges: int = 8,
) -> float:
    """Ferrari–Canny ε-metric (L1 variant): radius of the largest origin-centred ball inside the wrench space.

    The grasp wrench space is the convex hull of the friction-cone edge wrenches of every contact at unit
    normal force (``contact_wrenches``); ε is the distance from the origin to its nearest facet (in
    ``[f; τ/L]`` units, per unit total normal force).

    Args:
        points: Contact points, (n, 3), world frame, m.
        normals: Inward unit normals, (n, 3), world frame (pointing into the object).
        center: Object reference point, (3,), m.
        char_length: Torque scale ``L``, m.
        mu: Coulomb friction coefficient (>= 0).
        n_edges: Edges of the polyhedral cone approximation (>= 3).

    Returns:
        ε >= 0; 0.0 when the grasp is not force closure (origin not strictly inside the hull), including too
        few contacts or wrenches that do not span 6-D.
    """
    W = contact_wrenches(points, normals, center, char_length, mu, n_edges)
    if len(W) < 7:
        return 0.0
    s = np.linalg.svd(W, compute_uv=False)
    if s[5] <= _RANK_RTOL * s[0]:
        return 0.0  # wrenches confined to a lower-dimensional subspace: origin cannot be strictly inside
    try:
        hull = ConvexHull(W, qhull_options="QJ")
    except (QhullError, ValueError):
        return 0.0
    # rows are [n, offset] with unit outward n and n·x + offset <= 0 inside: distance(origin) = -offset
    offsets = hull.equations[:, -1]
    eps = float(-offsets.max())
    return eps if eps > 1e-12 else 0.0


QUALITY_METRICS: dict[str, Callable[..., float]] = {
    "gii": lambda p, n, c, L, mu=0.5, **_: gii(grasp_matrix(p, n, c, L)),
    "min_singular_value": lambda p, n, c, L, mu=0.5, **_: min_singular_value(grasp_matrix(p, n, c, L)),
    "ferrari_canny": lambda p, n, c, L, mu=0.5, **kw: ferrari_canny(p, n, c, L, mu, **kw),
}
"""Swappable quasi-static indices (SPEC §2): ``f(points, normals, center, char_length, mu=0.5) -> float``."""


def grasp_quality(
    metric: str,
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    mu: float = 0.5,
    **kwargs: int,
) -> float:
    """Evaluate the named index of ``QUALITY_METRICS`` (e.g. ``"gii"``) on a set of contacts."""
    try:
        fn = QUALITY_METRICS[metric]
    except KeyError:
        raise ValueError(
            f"unknown grasp quality metric {metric!r}; valid: {', '.join(QUALITY_METRICS)}"
        ) from None
    return fn(points, normals, center, char_length, mu=mu, **kwargs)
