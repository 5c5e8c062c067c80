"""Gaussian-mixture clustering of designed scoops, with the number of clusters chosen by BIC (SPEC §2).

The design proper ``x̂ = [dx, dy, length, width, gamma_s]`` (SI: m, m, m, m, rad) of every feasible optimized
design is z-scored per column, a ``sklearn.mixture.GaussianMixture`` (EM initialized by k-means) is fitted for
``K = 1 .. kmax``, and the ``K`` with the lowest BIC wins. The cluster means, mapped back to SI units and clipped
into ``DESIGN_BOUNDS``, are the scoops to print.

BIC is computed on the standardized data. Standardizing is an affine change of variables, which shifts the
log-likelihood of every model by the same constant (``n · Σ log σ_j``), so the BIC ranking over ``K`` is the same
as in SI units; only the printed values differ.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scoop_gym.design import CATALOGS, DESIGN_FIELDS, NO_SCOOP_NAME, ScoopDesign

COVARIANCE_TYPES: tuple[str, ...] = ("full", "diag", "tied", "spherical")
"""Covariance structures accepted by ``cluster_designs`` (those of ``sklearn.mixture.GaussianMixture``)."""

REG_COVAR = 1e-6
"""Added to the diagonal of every covariance, in standardized units (sklearn's default): keeps a component on
a zero-variance column (or on repeated designs) from going singular."""

MAX_ITER = 500
"""EM iteration cap per initialization (sklearn's default of 100 is sometimes short on tight clusters)."""

def n_parameters(k: int, covariance_type: str, d: int = len(DESIGN_FIELDS)) -> int:
    """Free parameters of a ``k``-component, ``d``-dimensional Gaussian mixture (means, covariances, weights)."""
    cov = {"full": k * d * (d + 1) // 2, "diag": k * d, "spherical": k, "tied": d * (d + 1) // 2}[covariance_type]
    return k * d + cov + k - 1


def max_components(n: int, covariance_type: str) -> int:
    """Largest ``K`` whose mixture has no more free parameters than there are designs (at least 1).

    Beyond it a component can collapse onto a few designs, its likelihood grows without bound (held back only
    by ``REG_COVAR``), and BIC then favours one cluster per handful of designs.
    """
    k = 1
    while n_parameters(k + 1, covariance_type) <= n:
        k += 1
    return k


_RESERVED_NAMES = frozenset({NO_SCOOP_NAME, "original", "native"})


@dataclass(frozen=True)
class ClusterResult:
    """Outcome of ``cluster_designs``. Clusters are ordered by weight, largest first.

    Attributes:
        k: Number of clusters ``K`` of the returned model (the BIC minimum, or the forced ``k``).
        k_bic: The ``K`` with the lowest BIC among ``ks`` (equals ``k`` unless ``k`` was forced).
        kmax: The ``kmax`` asked for; ``ks`` may stop short of it (see ``cluster_designs``).
        forced: Whether ``k`` was given by the caller rather than chosen by BIC.
        means: Cluster means, shape (K, 5), SI units, columns ``DESIGN_FIELDS``; not clipped to the bounds.
        weights: Mixture weights, shape (K,), summing to 1, descending.
        sizes: Number of designs assigned (maximum posterior) to each cluster, shape (K,).
        labels: Cluster index of each input row, shape (n,), in ``0 .. K-1`` (the order of ``means``).
        ks: The numbers of components tried, ``1 .. len(ks)``.
        bic: BIC of each ``K`` in ``ks`` (standardized data; lower is better), shape (len(ks),).
        center: Column means used to standardize, SI, shape (5,).
        scale: Column standard deviations used to standardize, SI, shape (5,) (1 for a zero-variance column).
        covariance_type: The ``GaussianMixture`` covariance structure.
        seed: The ``random_state`` of every fit.
    """

    k: int
    k_bic: int
    kmax: int
    forced: bool
    means: np.ndarray
    weights: np.ndarray
    sizes: np.ndarray
    labels: np.ndarray
    ks: tuple[int, ...]
    bic: np.ndarray
    center: np.ndarray
    scale: np.ndarray
    covariance_type: str
    seed: int

    @property
    def n(self) -> int:
        """Number of designs clustered."""
        return int(self.labels.shape[0])

    def describe_k(self) -> str:
        """How ``K`` was chosen, in words (for tables and the CLI)."""
        top = len(self.ks)
        cap = "" if top >= self.kmax else (
            f"; kmax {self.kmax} capped to {top} by the {self.n} designs (no more free parameters than "
            f"designs, {self.covariance_type} covariance)"
        )
        if self.forced:
            return f"K = {self.k} forced (BIC minimum K = {self.k_bic} over K = 1..{top}{cap})"
        return f"K = {self.k} by BIC over K = 1..{top}{cap}"


def _gaussian_mixture():
    try:
        from sklearn.mixture import GaussianMixture
    except ImportError as exc:  # optional dependency (the "learn" extra)
        raise ImportError(
            "clustering needs scikit-learn: pip install 'scoop_gym[learn]' (or pip install scikit-learn)"
        ) from exc
    return GaussianMixture


def _check_design_matrix(X: np.ndarray | Sequence[Sequence[float]]) -> np.ndarray:
    try:
        arr = np.asarray(X, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"X must be an (n, 5) array of numbers {list(DESIGN_FIELDS)}") from exc
    if arr.ndim != 2 or arr.shape[1] != len(DESIGN_FIELDS):
        raise ValueError(f"X must have shape (n, 5), columns {list(DESIGN_FIELDS)} (SI); got {arr.shape}")
    if arr.shape[0] < 2:
        raise ValueError(f"clustering needs at least 2 designs, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("X must be finite (no NaN or inf)")
    return arr


def _fit_all(GaussianMixture, Z: np.ndarray, k_top: int, covariance_type: str, n_init: int, seed: int):
    """Fit one mixture per ``K = 1 .. k_top`` to standardized designs ``Z``; returns (models, BICs)."""
    models, bics = [], []
    for n_comp in range(1, k_top + 1):
        gmm = GaussianMixture(
            n_components=n_comp,
            covariance_type=covariance_type,
            init_params="kmeans",
            n_init=n_init,
            max_iter=MAX_ITER,
            reg_covar=REG_COVAR,
            random_state=seed,
        )
        with warnings.catch_warnings():
            # EM that stops at max_iter still returns its best fit; the BIC judges it like any other.
            warnings.filterwarnings("ignore", message=".*converge.*")
            gmm.fit(Z)
        models.append(gmm)
        bics.append(float(gmm.bic(Z)))
    return models, bics


def cluster_designs(
    X: np.ndarray | Sequence[Sequence[float]],
    kmax: int = 8,
    seed: int = 0,
    covariance_type: str = "full",
    n_init: int = 20,
    k: int | None = None,
) -> ClusterResult:
    """Fit Gaussian mixtures for ``K = 1 .. kmax`` to designs and keep the one with the lowest BIC.

    Deterministic for a given ``seed``: every fit uses ``random_state=seed``.

    Args:
        X: Designs, shape (n, 5), columns ``[dx, dy, length, width, gamma_s]`` (SI: m, rad), n >= 2.
        kmax: Largest ``K`` tried; capped at the number of distinct designs and at ``max_components`` (no
            more free parameters than designs: e.g. 7 full-covariance components for 150 designs).
        seed: ``random_state`` of the k-means initialization and EM.
        covariance_type: One of ``COVARIANCE_TYPES``.
        n_init: k-means-initialized EM restarts per ``K``; the best likelihood is kept.
        k: Force this many clusters instead of the BIC minimum (the BIC curve is still computed, over
            ``1 .. max(capped kmax, k)``); only the distinct-designs limit applies to it.

    Returns:
        A ``ClusterResult``; clusters sorted by weight, descending.

    Raises:
        ValueError: Bad ``X`` (shape, non-finite, fewer than 2 rows), ``kmax``/``k``/``n_init`` < 1, ``k``
            larger than the number of distinct designs, or an unknown ``covariance_type``.
    """
    arr = _check_design_matrix(X)
    for name, value in (("kmax", kmax), ("n_init", n_init), ("k", k)):
        if value is not None and (isinstance(value, bool) or int(value) != value or value < 1):
            raise ValueError(f"{name} must be an integer >= 1, got {value!r}")
    if covariance_type not in COVARIANCE_TYPES:
        raise ValueError(f"unknown covariance_type {covariance_type!r}; valid: {', '.join(COVARIANCE_TYPES)}")
    n_distinct = len(np.unique(arr, axis=0))
    if k is not None and k > n_distinct:
        raise ValueError(f"k = {k} clusters need at least {k} distinct designs; got {n_distinct}")
    k_top = min(max(min(int(kmax), max_components(n_distinct, covariance_type)), int(k or 0)), n_distinct)

    center = arr.mean(axis=0)
    scale = arr.std(axis=0)
    scale = np.where(scale > 0.0, scale, 1.0)  # a constant column stays 0 after centring
    Z = (arr - center) / scale

    GaussianMixture = _gaussian_mixture()
    from threadpoolctl import threadpool_limits  # a scikit-learn dependency

    # One BLAS/OpenMP thread: a few hundred 5-D designs are far too small to gain from threads, and on a busy
    # machine the k-means/EM thread pools oversubscribe the cores (measured 8x slower on 2 loaded cores). It
    # also keeps the floating-point reduction order, hence the result, independent of the core count.
    with threadpool_limits(limits=1):
        models, bics = _fit_all(GaussianMixture, Z, k_top, covariance_type, int(n_init), seed)
    bic = np.array(bics)
    k_bic = int(np.argmin(bic)) + 1
    k_use = int(k) if k is not None else k_bic
    gmm = models[k_use - 1]

    means = gmm.means_ * scale + center
    weights = np.asarray(gmm.weights_, dtype=np.float64)
    raw_labels = gmm.predict(Z)
    # Largest weight first; ties broken by the mean vector so the order never depends on EM's labelling.
    order = sorted(range(k_use), key=lambda i: (-round(weights[i], 12), *means[i]))
    rank = np.empty(k_use, dtype=np.int64)
    rank[order] = np.arange(k_use)
    labels = rank[raw_labels]
    sizes = np.bincount(labels, minlength=k_use)
    return ClusterResult(
        k=k_use,
        k_bic=k_bic,
        kmax=int(kmax),
        forced=k is not None,
        means=means[order],
        weights=weights[order],
        sizes=sizes,
        labels=labels,
        ks=tuple(range(1, k_top + 1)),
        bic=bic,
        center=center,
        scale=scale,
        covariance_type=covariance_type,
        seed=int(seed),
    )


def scoop_names(hand: str, k: int, prefix: str | None = None) -> list[str]:
    """Names ``<prefix>1 .. <prefix>K`` for the clustered scoops (default prefix ``"<hand>-"``: ``ssg-1``).

    Raises:
        ValueError: A name that a catalog file cannot hold (empty, a comma, ``none``/``original``), or one
            that collides with a built-in catalog name of any hand (it would shadow it in ``--scoops``).
    """
    prefix = f"{hand}-" if prefix is None else prefix
    names = [f"{prefix}{i}" for i in range(1, k + 1)]
    builtin = {n.lower(): h for h, cat in CATALOGS.items() for n in cat}
    for name in names:
        key = name.strip().lower()
        if not key or "," in name or name != name.strip() or key in _RESERVED_NAMES:
            raise ValueError(f"scoop name {name!r} (prefix {prefix!r}) is empty, reserved or has a comma or "
                             "surrounding spaces")
        if key in builtin:
            raise ValueError(f"scoop name {name!r} (prefix {prefix!r}) collides with built-in scoop "
                             f"{name!r} of hand {builtin[key]!r}; choose another prefix")
    return names


def clip_to_bounds(mean: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Clip a design vector (SI) into ``DESIGN_BOUNDS``; returns it and the names of the fields clipped."""
    lo, hi = ScoopDesign.bounds()
    clipped = np.clip(mean, lo, hi)
    moved = [f for f, a, b in zip(DESIGN_FIELDS, mean, clipped, strict=True) if not math.isclose(a, b)]
    return clipped, moved


def result_designs(result: ClusterResult, names: Sequence[str]) -> tuple[list[ScoopDesign], dict[str, list[str]]]:
    """The cluster means as named ``ScoopDesign`` s, clipped into ``DESIGN_BOUNDS``.

    A mean of designs inside the bounds lies inside them too, so clipping only acts on inputs that already
    stray outside (or by float round-off); it is reported rather than silent.

    Returns:
        ``(designs, clipped)``: the designs in cluster order, and ``{name: [fields clipped]}`` for each scoop
        whose mean had to be clipped.
    """
    if len(names) != result.k:
        raise ValueError(f"{result.k} clusters need {result.k} names, got {len(names)}")
    designs, clipped = [], {}
    for name, mean in zip(names, result.means, strict=True):
        vec, moved = clip_to_bounds(mean)
        if moved:
            clipped[name] = moved
        designs.append(ScoopDesign.from_vector(vec, name=name))
    return designs, clipped
