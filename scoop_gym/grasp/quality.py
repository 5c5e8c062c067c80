"""Quasi-static grasp quality: grasp matrix, GII, Ferrari–Canny ε, and a force-aware margin.

Conventions:

* Everything is in one frame, the world frame, **z up** (gravity along −z): contact ``points`` (n, 3) in m,
  inward unit ``normals`` (n, 3) that point *into* the object (the direction a finger pushes), and the object
  reference point ``center`` (3,) in m (its centre of mass).
* Hard-finger contacts (point contact with friction): each transmits a 3-D force, expressed in world
  coordinates, so contact ``i`` contributes the block ``G_i = [I3; skew(p_i − c) / L]`` (6 × 3), and
  ``G = [G_1 … G_n]`` is 6 × 3n. With world-frame force coordinates the normals do not enter ``G``; they
  matter for friction cones.
* Torques are divided by a characteristic length ``L`` of the object (m; e.g. its bounding-sphere radius), so
  the wrench ``[f; τ/L]`` has the units of a force and the indices are invariant to the unit of length
  (scale points, centre and ``L`` together and nothing changes).

**Contacts push, never pull.** A contact force ``f_i`` has ``f_i · n_i ≥ 0`` and lies in its friction cone
``|f_t| ≤ μ_i f_n``. Every index of :data:`QUALITY_METRICS` respects that:

* the objects are convex hulls around their centre of mass, and an inward normal of a convex body points to
  the side the body is on, ``n_i · (c − p_i) > 0``. A contact whose "inward" normal points away from ``c``
  could only act by pulling the surface: it carries no force (:func:`push_capable`);
* ``gii`` and ``min_singular_value`` are geometric (they see hard-finger contacts that could pull), so they are
  **gated**: they score 0 unless push-only forces inside the friction cones can hold the object against its
  weight and the lift's inertia (:func:`can_hold`). Gating keeps the index the source optimizes while
  refusing the contact sets that could only hold the object by pulling on it (all contacts on one side, a
  plate alone, fingers only on top);
* ``ferrari_canny`` builds its wrench space from friction-cone edges at positive normal force: push-only by
  construction;
* ``force_margin`` (:func:`force_margin`) is push-only, friction-limited and force-limited by definition.

The force-aware quantities take a :class:`GraspContext`: the object's mass, each contact's friction
coefficient, and the hand's drive limits (torque limits and the lever arms of the contacts about them).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

# The simulation's gravity (m/s²) and the scripted lift's acceleration limit (m/s²): while the object is lifted,
# the contacts carry m (g + a) = 1.10 × its weight.
from scoop_gym.control.scripted import LIFT_ACCELERATION
from scoop_gym.sim.settings import GRAVITY as STANDARD_GRAVITY

_RANK_RTOL = 1e-9  # singular values below rtol·σmax count as zero (no physical grasp is that ill-conditioned)

CONE_FACETS = 8
"""Facets of the linearized friction cones (inscribed: a force inside the polygon is inside the true cone)."""

HOLD_TOL = 1e-9
"""Relative residual under which the load counts as balanced by push-only forces (:func:`can_hold`)."""

_PUSH_TOL = 1e-9  # n·(c − p) must exceed this fraction of L for a contact to push toward the centre


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices of vectors ``v`` (..., 3) -> (..., 3, 3), ``skew(a) @ b = a × b``."""
    out = np.zeros((*v.shape, 3))
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -z, y, -x
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = z, -y, x
    return out


def cross3(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross(a, b)`` of vectors (..., 3), broadcast: the same products and differences in the same order, so
    the same bits, without ``np.cross``'s axis handling, which costs more than the arithmetic on a few vectors
    (the quasi-static evaluator calls it thousands of times per design run)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast(a0, b0).shape + (3,))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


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
        norms = np.sqrt(np.einsum("ij,ij->i", n, n))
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
    return _grasp_matrix(p, c, L)


def _grasp_matrix(p: np.ndarray, c: np.ndarray, L: float) -> np.ndarray:
    """:func:`grasp_matrix` of checked inputs."""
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
    t1 = cross3(n, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, cross3(n, t1)


def _check_mu(mu, n: int) -> np.ndarray:
    """Friction coefficients as an (n,) array: a scalar for every contact, or one per contact."""
    m = np.asarray(mu, dtype=np.float64)
    if m.ndim == 0:
        m = np.full(n, float(m))
    if m.shape != (n,):
        raise ValueError(f"mu must be a scalar or have one entry per contact ({n}), got shape {m.shape}")
    if not (np.all(np.isfinite(m)) and np.all(m >= 0)):
        raise ValueError(f"mu must be a non-negative friction coefficient, got {mu!r}")
    return m


def contact_wrenches(
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    mu: float | np.ndarray,
    n_edges: int = 8,
) -> np.ndarray:
    """Wrenches ``[f; (p − c) × f / L]`` of the linearized friction-cone edges, unit normal force.

    Each cone is approximated by ``n_edges`` edges ``f = n + μ (cos θ_j t1 + sin θ_j t2)``; with ``μ = 0``
    everywhere only the normal force is used. ``mu`` is one coefficient for every contact or one per contact
    (n,). Returns shape (n · n_edges, 6) (or (n, 6) when ``μ = 0``).
    """
    p, n, c, L = _check_inputs(points, normals, center, char_length)
    if n is None:
        raise ValueError("normals are required for friction cones")
    m = _check_mu(mu, len(p))
    if int(n_edges) != n_edges or n_edges < 3:
        raise ValueError(f"n_edges must be an integer >= 3, got {n_edges!r}")
    if not np.any(m > 0):
        forces = n[:, None, :]
    else:
        t1, t2 = _tangent_basis(n)
        th = 2 * np.pi * np.arange(int(n_edges)) / int(n_edges)
        d = np.cos(th)[None, :, None] * t1[:, None, :] + np.sin(th)[None, :, None] * t2[:, None, :]
        forces = n[:, None, :] + m[:, None, None] * d
    r = (p - c)[:, None, :]
    torques = np.cross(np.broadcast_to(r, forces.shape), forces) / L
    return np.concatenate([forces, torques], axis=-1).reshape(-1, 6)


def ferrari_canny(
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    mu: float | np.ndarray,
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
        mu: Coulomb friction coefficient (>= 0), one for all contacts or one per contact (n,).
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


# ---------------------------------------------------------------------------------------------- push-only forces
@dataclass(frozen=True)
class GraspContext:
    """What the force-aware indices need besides the contact geometry (SI units, world frame z up).

    Attributes:
        mass: the object's mass, kg.
        mu: Coulomb friction coefficient of each contact, (n,) (PyBullet multiplies the two bodies'
            coefficients: finger pad × object, plate × object).
        levers: (g, n), m: lever arm of contact ``i``'s normal force about drive ``k`` (a finger joint, the
            scoop hinge), 0 where the contact does not load it.
        torque_limits: (g,), N·m: the most torque each drive can apply (a joint's drive limit, the hinge's
            yield torque).
        sources: which part made each contact (``"plate"`` or a finger's name); informative only.
        lift_acceleration: upward acceleration the contacts must give the object, m/s².
    """

    mass: float
    mu: np.ndarray
    levers: np.ndarray
    torque_limits: np.ndarray
    sources: tuple[str, ...] = ()
    lift_acceleration: float = LIFT_ACCELERATION

    def __post_init__(self):
        mu = np.asarray(self.mu, dtype=np.float64).reshape(-1)
        n = len(mu)
        limits = np.asarray(self.torque_limits, dtype=np.float64).reshape(-1)
        levers = np.asarray(self.levers, dtype=np.float64)
        if levers.size == 0:
            levers = levers.reshape(len(limits), n)
        if not (math.isfinite(self.mass) and self.mass > 0):
            raise ValueError(f"mass must be a positive finite mass in kg, got {self.mass!r}")
        if not (np.all(np.isfinite(mu)) and np.all(mu >= 0)):
            raise ValueError("mu must be finite and non-negative")
        if levers.shape != (len(limits), n):
            raise ValueError(f"levers must have shape (drives, contacts) = ({len(limits)}, {n}), got {levers.shape}")
        if not (np.all(np.isfinite(levers)) and np.all(levers >= 0) and np.all(np.isfinite(limits))
                and np.all(limits >= 0)):
            raise ValueError("levers and torque_limits must be finite and non-negative")
        if self.sources and len(self.sources) != n:
            raise ValueError(f"sources must name every contact ({n}), got {len(self.sources)}")
        if not (math.isfinite(self.lift_acceleration) and self.lift_acceleration > -STANDARD_GRAVITY):
            raise ValueError(f"lift_acceleration must be finite and > -g, got {self.lift_acceleration!r}")
        for name, value in (("mu", mu), ("levers", levers), ("torque_limits", limits)):
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        object.__setattr__(self, "sources", tuple(self.sources))

    @classmethod
    def uniform(cls, n: int, mu: float, mass: float = 1.0) -> GraspContext:
        """``n`` contacts of friction ``mu`` and no drive limits (enough for :func:`can_hold`)."""
        return cls(mass, np.full(int(n), float(mu)), np.zeros((0, int(n))), np.zeros(0))

    @property
    def n_contacts(self) -> int:
        return len(self.mu)

    @property
    def weight(self) -> float:
        """The object's weight ``m g``, N: the unit of :func:`force_margin`."""
        return self.mass * STANDARD_GRAVITY

    def subset(self, keep: np.ndarray) -> GraspContext:
        """The context of the contacts selected by the boolean mask ``keep`` (n,)."""
        keep = np.asarray(keep, dtype=bool)
        sources = tuple(s for s, k in zip(self.sources, keep, strict=True) if k) if self.sources else ()
        return GraspContext(self.mass, self.mu[keep], self.levers[:, keep], self.torque_limits, sources,
                            self.lift_acceleration)


def push_capable(points: np.ndarray, normals: np.ndarray, center: np.ndarray) -> np.ndarray:
    """Which contacts can push the object: inward normal toward the centre, ``n_i · (c − p_i) > 0``, (n,) bool.

    For a convex body containing ``c`` this holds for every true inward normal; a normal that points away from
    ``c`` would make the contact pull on the surface.
    """
    p = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    n = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    c = np.asarray(center, dtype=np.float64).reshape(3)
    scale = max(float(np.abs(p - c).max(initial=0.0)), 1e-300)
    return np.einsum("ij,ij->i", n, c - p) > _PUSH_TOL * scale * np.sqrt(np.einsum("ij,ij->i", n, n))


def _load_tangents(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit tangents (n, 3): ``t1`` the upward tangent (where the normal is not vertical), ``t2 = n × t1``."""
    # t1 ∝ z − n_z n, whose length is √(1 − n_z²); then n × t1 = n × z / √(1 − n_z²) = (n_y, −n_x, 0) / √(…).
    horizontal = np.sqrt(n[:, 0] ** 2 + n[:, 1] ** 2)
    t1 = -n[:, 2:3] * n
    t1[:, 2] += 1.0
    t2 = np.zeros_like(n)
    t2[:, 0], t2[:, 1] = n[:, 1], -n[:, 0]
    flat = horizontal < 1e-9
    if flat.any():
        t1[flat], t2[flat] = _tangent_basis(n[flat])
        horizontal[flat] = 1.0
    t1 /= horizontal[:, None]
    t2 /= horizontal[:, None]
    return t1, t2


_CONE_ANGLES = 2 * np.pi * np.arange(CONE_FACETS) / CONE_FACETS
_CONE_COS = math.cos(math.pi / CONE_FACETS)


def _holding_lp(p: np.ndarray, n: np.ndarray, c: np.ndarray, L: float, ctx: GraspContext, limited: bool):
    """The push-only holding LP in standard form ``A x = b, x ≥ 0``, forces in units of the weight ``m g``.

    Contact ``i``'s force is ``f_i = d v_i + Σ_j λ_ij e_ij`` with ``λ ≥ 0``: ``e_ij = n_i + μ_i (cos θ_j t1_i +
    sin θ_j t2_i)`` are the :data:`CONE_FACETS` edges of its inscribed polygonal cone (``θ_j = 2πj/K``, ``t1``
    the upward tangent, so one edge lies along it), whose facets stand at ``μ_c = μ cos(π/K)``; and
    ``v_i = n_i √(1 + μ_c²)/μ_c`` is the axis point whose distance to every facet plane is 1. So ``f_i − d v_i``
    inside the cone is exactly "``f_i`` at least ``d`` from every facet". Columns ``x = [λ (n K), d, s]``, ``s``
    the slack of each loaded drive (only when ``limited``); rows: the object's wrench ``[Σ f; Σ (p − c) × f /
    L] = [(1 + a/g) z; 0]``, then ``Σ_i ℓ_ki f_n,i + d Σ_i ℓ_ki + s_k = τ_k / (m g)``. Returns ``(A, b)``.
    """
    k = len(p)
    t1, t2 = _load_tangents(n)
    basis = np.stack([n, t1, t2], axis=-1)  # (k, 3, 3): local (normal, t1, t2) -> world
    H = np.concatenate([basis, _skew(p - c) @ basis / L], axis=1)  # (k, 6, 3): local force -> wrench
    local = np.empty((k, 3, CONE_FACETS))
    local[:, 0] = 1.0
    local[:, 1] = ctx.mu[:, None] * np.cos(_CONE_ANGLES)
    local[:, 2] = ctx.mu[:, None] * np.sin(_CONE_ANGLES)
    edges = H @ local  # (k, 6, K)
    b = np.array([0.0, 0.0, 1.0 + ctx.lift_acceleration / STANDARD_GRAVITY, 0.0, 0.0, 0.0])
    if not limited:
        return edges.transpose(1, 0, 2).reshape(6, k * CONE_FACETS), b
    mu_c = ctx.mu * _CONE_COS
    depth = np.sqrt(1.0 + mu_c**2) / mu_c  # v_i · n_i (force_margin returns early where μ = 0)
    loaded = _binding_drives(ctx.levers, ctx.torque_limits)
    g = len(loaded)
    A = np.zeros((6 + g, k * CONE_FACETS + 1 + g))
    A[:6, :k * CONE_FACETS] = edges.transpose(1, 0, 2).reshape(6, k * CONE_FACETS)
    A[:6, k * CONE_FACETS] = depth @ H[:, :, 0]  # Σ_i G_i v_i
    lev = ctx.levers[loaded]  # (g, k)
    A[6:, :k * CONE_FACETS] = np.repeat(lev, CONE_FACETS, axis=1)
    A[6:, k * CONE_FACETS] = lev @ (depth + 1.0)
    A[6:, k * CONE_FACETS + 1:] = np.eye(g)
    return A, np.r_[b, ctx.torque_limits[loaded] / ctx.weight]


def _binding_drives(levers: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Indices of the drives whose limit rows are not implied by another's (and that load some contact).

    Drive ``k``'s row ``ℓ_k · f_n + d ℓ_k · (depth + 1) ≤ τ_k`` (``f_n``, ``d`` ≥ 0) follows from drive
    ``j``'s when ``τ_j > 0`` and ``ℓ_k τ_j ≤ ℓ_j τ_k`` for every contact: e.g. a finger's distal joints, where
    its proximal joint's longer levers over its torque limit bind first. Dropping implied rows leaves the LP's
    solution unchanged and makes it smaller.
    """
    loaded = np.flatnonzero(levers.max(axis=1, initial=0.0) > 0)
    if len(loaded) < 2:
        return loaded
    lev, tau = levers[loaded], limits[loaded]
    # implied[k, j]: row k follows from row j (j != k, τ_j > 0); of identical rows the first is kept.
    implied = np.all(lev[:, None, :] * tau[None, :, None] <= lev[None, :, :] * tau[:, None, None], axis=2)
    implied &= tau[None, :] > 0
    np.fill_diagonal(implied, False)
    same = implied & implied.T
    implied &= ~same | (np.arange(len(loaded))[:, None] > np.arange(len(loaded))[None, :])
    return loaded[~implied.any(axis=1)]


def _solve_margin(A: np.ndarray, b: np.ndarray, n_contacts: int) -> float | None:
    """Largest ``d`` of the limited holding LP, or None where no push-only forces hold within the limits."""
    from scoop_gym.grasp import lp

    n_margin = n_contacts * CONE_FACETS  # the column of d
    c = np.zeros(A.shape[1])
    c[n_margin] = 1.0
    status, x = lp.maximize(c, A, b)
    if status == "pivot_limit":  # never seen; HiGHS settles it
        from scipy.optimize import linprog

        res = linprog(-c, A_eq=A, b_eq=b, bounds=(0, None), method="highs")
        status, x = {0: "optimal", 2: "infeasible"}.get(res.status, res.message), res.x
    if status == "infeasible":
        return None
    if status != "optimal":
        raise RuntimeError(f"holding LP: {status}")
    return float(x[n_margin])


def _push_only_inputs(points, normals, center, char_length, mu, context):
    """Checked inputs restricted to the contacts that can push; the matching context."""
    p, n, c, L = _check_inputs(points, normals, center, char_length)
    if n is None:
        raise ValueError("normals are required for push-only contacts")
    ctx = context if context is not None else GraspContext.uniform(len(p), mu)
    if ctx.n_contacts != len(p):
        raise ValueError(f"the context describes {ctx.n_contacts} contacts, the points {len(p)}")
    keep = push_capable(p, n, c)
    if keep.all():
        return p, n, c, L, ctx
    return p[keep], n[keep], c, L, ctx.subset(keep)


def can_hold(
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    mu: float | np.ndarray = 0.5,
    context: GraspContext | None = None,
) -> bool:
    """Whether push-only contact forces inside the friction cones balance the weight and the lift's inertia.

    Drive limits are ignored (any force the cones allow is available). Contacts that cannot push
    (:func:`push_capable`) carry no force.

    Args:
        points: Contact points, (n, 3), world frame (z up), m.
        normals: Inward unit normals, (n, 3).
        center: The object's centre of mass, (3,), m.
        char_length: Torque scale ``L``, m (conditioning only).
        mu: Friction coefficient(s), used when ``context`` is None.
        context: Per-contact friction and the lift acceleration.
    """
    p, n, c, L, ctx = _push_only_inputs(points, normals, center, char_length, mu, context)
    return _holds(p, n, c, L, ctx)


def _holds(p: np.ndarray, n: np.ndarray, c: np.ndarray, L: float, ctx: GraspContext) -> bool:
    """:func:`can_hold` on checked, push-capable contacts."""
    if len(p) == 0:
        return False
    from scipy.optimize import nnls

    # The load must lie in the cone spanned by the contacts' edge wrenches: a non-negative combination of
    # the columns reproduces it exactly (Lawson–Hanson NNLS is exact and finite; residual 0 iff feasible).
    A, b = _holding_lp(p, n, c, L, ctx, limited=False)
    _, residual = nnls(A, b, maxiter=10 * A.shape[1])
    return bool(residual <= HOLD_TOL * float(np.linalg.norm(b)))


def force_margin(
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    context: GraspContext,
) -> float:
    """Force margin ρ = d* / (m g): how far the best push-only holding forces stay from every limit.

    In the spirit of the potential contact robustness of Pozzi, Malvezzi and Prattichizzo (RA-L 2017,
    SynGrasp's PCR): among contact forces ``f_i`` that

    (a) lie inside their (linearized) friction cones ``|f_t,i| ≤ μ_i f_n,i``,
    (b) balance the object's weight and the lift's inertia, ``Σ f_i = m (g + a) z`` with no net torque about
        the centre of mass,
    (c) stay within what the hand can apply, ``Σ_i ℓ_ki f_n,i ≤ τ_k`` for each drive ``k`` (``τ_k`` the torque
        it can apply, ``ℓ_ki`` the moment arm of contact ``i``'s normal force about it; in the evaluator a
        finger joint's tendon–spring torque where it stopped and the scoop hinge's yield torque),

    ``d*`` (N) is the largest ``d`` such that every ``f_i`` is at least ``d`` from its cone's boundary
    (Euclidean distance, to the inscribed :data:`CONE_FACETS`-facet cone) and every drive could still give each
    contact it carries ``d`` more normal force: a force perturbation of ``d*`` at any contact neither makes it
    slip nor overloads the hand. As in PCR every contact is engaged: a cone's apex is on its boundary, so each
    contact presses with at least ``d √(1 + μ_c²) / μ_c`` (``μ_c = μ cos(π/K)``, the facets' slope).
    SynGrasp's PCR scores the same constraints by a smooth barrier cost; the largest common margin is its
    linear, exact counterpart: one small linear program
    (:mod:`scoop_gym.grasp.lp`).

    Dividing by the weight makes ρ dimensionless and comparable across objects: ρ = 0.1 means every contact can
    take a push of a tenth of the object's weight in any direction without slipping, and that much more normal
    force within the drives. ρ = 0 when no such forces exist (the contacts
    cannot hold the object, or only beyond the hand's limits). Contacts that cannot push
    (:func:`push_capable`) carry no force.

    Args:
        points: Contact points, (n, 3), world frame (z up), m.
        normals: Inward unit normals, (n, 3).
        center: The object's centre of mass, (3,), m.
        char_length: Torque scale ``L``, m (conditioning only: ρ does not depend on it).
        context: Mass, per-contact friction, drive limits; some contact must load a drive (a contact that
            loads none is held by the structure: only its friction cone limits it).

    Returns:
        ρ >= 0 (dimensionless).
    """
    if context is None:
        raise ValueError("force_margin needs a GraspContext (mass, per-contact friction, drive limits)")
    p, n, c, L, ctx = _push_only_inputs(points, normals, center, char_length, 0.0, context)
    if len(p) == 0:
        return 0.0
    if not np.any(ctx.levers > 0):
        raise ValueError("force_margin: no contact loads a drive (context.levers are all 0): the margin is unbounded")
    if np.any(ctx.mu <= 0):
        return 0.0  # a frictionless contact's force lies on its "cone" (the normal): no margin
    d = _solve_margin(*_holding_lp(p, n, c, L, ctx, limited=True), len(p))
    return 0.0 if d is None else d


def _gated(index: Callable[[np.ndarray], float]) -> Callable[..., float]:
    """A geometric index of ``G`` that scores 0 unless push-only forces can hold the object (:func:`can_hold`)."""

    def quality(p, n, c, L, mu=0.5, context=None, **_):
        p, n, c, L, ctx = _push_only_inputs(p, n, c, L, mu, context)
        if len(p) == 0:
            return 0.0
        value = index(_grasp_matrix(p, c, L))  # p, c, L checked above
        return value if value > 0 and _holds(p, n, c, L, ctx) else 0.0

    return quality


def _ferrari_canny(p, n, c, L, mu=0.5, context=None, **kw):
    p, n, c, L, ctx = _push_only_inputs(p, n, c, L, mu, context)
    return ferrari_canny(p, n, c, L, ctx.mu, **kw) if len(p) else 0.0


def _force_margin(p, n, c, L, mu=0.5, context=None, **_):
    # ρ/(1 + ρ): bounded in [0, 1) like GII, ½ where the margin equals the weight. The objective adds the
    # alignment term 1/(1 + Δγ) ≤ 1; with the raw ρ (up to 10 on light objects) the GA left a tenth of the
    # plates 65–70° off the wall (300-pair runs of both hands, docs/design.md).
    rho = force_margin(p, n, c, L, context)
    return rho / (1.0 + rho)


QUALITY_METRICS: dict[str, Callable[..., float]] = {
    "gii": _gated(gii),
    "min_singular_value": _gated(min_singular_value),
    "ferrari_canny": _ferrari_canny,
    "force_margin": _force_margin,
}
"""Swappable quasi-static indices (SPEC §2): ``f(points, normals, center, char_length, mu=0.5, context=None)``.

``mu`` is every contact's friction coefficient when no :class:`GraspContext` is given; ``context`` gives
per-contact friction, the object's mass and the hand's drive limits (``force_margin`` requires it). Every index
is push-only (module doc). ``"force_margin"`` scores ρ/(1 + ρ) of :func:`force_margin`'s ρ, so that every index
lies in [0, 1] next to the objective's alignment term.
"""

DEFAULT_QUALITY = "gii"
"""The index ``scoop-gym design`` and the evaluator optimize unless told otherwise. The fidelity study of physics
version 3 (docs/design.md) chose among the indices on a selection half of its pairs: none beat GII there by more
than a Spearman ρ's noise (about 0.1), so the source's index stays the default."""


def grasp_quality(
    metric: str,
    points: np.ndarray,
    normals: np.ndarray,
    center: np.ndarray,
    char_length: float,
    mu: float = 0.5,
    context: GraspContext | None = None,
    **kwargs: int,
) -> float:
    """Evaluate the named index of ``QUALITY_METRICS`` (e.g. ``"gii"``) on a set of contacts."""
    try:
        fn = QUALITY_METRICS[metric]
    except KeyError:
        raise ValueError(
            f"unknown grasp quality metric {metric!r}; valid: {', '.join(QUALITY_METRICS)}"
        ) from None
    return fn(points, normals, center, char_length, mu=mu, context=context, **kwargs)
