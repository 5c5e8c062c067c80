"""Figures of a clustering run: BIC against K, and the designs by cluster (PNG, matplotlib's Agg canvas).

Figures are built on ``matplotlib.figure.Figure`` with an Agg canvas, never through ``pyplot``, so no global
backend or figure state is touched; each PNG is written atomically.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from scoop_gym.atomic import atomic_write_bytes
from scoop_gym.design import DESIGN_FIELDS, ScoopDesign

from .gmm import ClusterResult

AXIS_LABELS: dict[str, str] = {
    "dx": "δx (mm)",
    "dy": "δy (mm)",
    "length": "l (mm)",
    "width": "w (mm)",
    "gamma_s": "γs (deg)",
}
"""Axis label of each design field, in display units."""


def to_display(X: np.ndarray) -> np.ndarray:
    """Design rows (n, 5) in SI (m, rad) to display units (mm, deg)."""
    X = np.atleast_2d(np.asarray(X, dtype=np.float64))
    out = X * 1e3
    j = DESIGN_FIELDS.index("gamma_s")
    out[:, j] = np.degrees(X[:, j])
    return out


def _figure(**kwargs):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def _save(fig, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return atomic_write_bytes(path, buf.getvalue())


def plot_bic(result: ClusterResult, path: str | os.PathLike[str], title: str = "") -> Path:
    """BIC against the number of components, the chosen ``K`` marked (and the BIC minimum, if forced)."""
    fig = _figure(figsize=(5.0, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ks = np.array(result.ks)
    ax.plot(ks, result.bic, "o-", color="0.3", label="BIC")
    ax.plot([result.k], [result.bic[result.k - 1]], "o", ms=12, mfc="none", mec="tab:red", mew=2,
            label=f"chosen K = {result.k}")
    if result.k != result.k_bic:
        ax.plot([result.k_bic], [result.bic[result.k_bic - 1]], "s", ms=10, mfc="none", mec="tab:blue", mew=2,
                label=f"BIC minimum K = {result.k_bic}")
    ax.set_xticks(ks)
    ax.set_xlabel("number of components K")
    ax.set_ylabel("BIC (standardized designs; lower is better)")
    ax.set_title(title or f"GMM ({result.covariance_type} covariance), n = {result.n}")
    ax.grid(alpha=0.3)
    ax.legend()
    return _save(fig, path)


def plot_clusters(
    X: np.ndarray,
    result: ClusterResult,
    scoops: Sequence[ScoopDesign],
    path: str | os.PathLike[str],
    title: str = "",
) -> Path:
    """Pairwise scatter of the five design fields (mm, deg), coloured by cluster; the scoops marked ``x``.

    Below the diagonal: one panel per pair of fields; on the diagonal: per-cluster histograms.

    Args:
        X: The clustered designs, shape (n, 5), SI, in the row order of ``result.labels``.
        result: The clustering.
        scoops: The scoops printed (cluster means clipped to the bounds), in cluster order.
        path: PNG file.
        title: Figure title (default: K and n).
    """
    from matplotlib.lines import Line2D

    D = to_display(X)
    M = to_display(np.array([s.to_vector() for s in scoops]))
    names = [s.name or f"C{i + 1}" for i, s in enumerate(scoops)]
    nf = len(DESIGN_FIELDS)
    # Fixed margins, not constrained layout: a 5×5 grid is several times faster to lay out this way.
    fig = _figure(figsize=(11.0, 10.0))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.06, top=0.94, wspace=0.32, hspace=0.32)
    colors = [f"C{i % 10}" for i in range(result.k)]
    for r in range(nf):
        for c in range(r + 1):  # lower triangle and diagonal only
            ax = fig.add_subplot(nf, nf, r * nf + c + 1)
            if r == c:
                lo, hi = D[:, c].min(), D[:, c].max()
                bins = np.linspace(lo, hi if hi > lo else lo + 1.0, 21)
                ax.hist([D[result.labels == j, c] for j in range(result.k)], bins=bins, color=colors,
                        histtype="stepfilled", alpha=0.6)
                ax.set_ylabel("count" if c == 0 else "", fontsize=8)
            else:
                ax.scatter(D[:, c], D[:, r], s=8, c=[colors[j] for j in result.labels], alpha=0.5,
                           linewidths=0)
                ax.scatter(M[:, c], M[:, r], s=80, c="k", marker="x", linewidths=2.5)
                ax.scatter(M[:, c], M[:, r], s=50, c=colors, marker="x", linewidths=1.5)
                if c == 0:
                    ax.set_ylabel(AXIS_LABELS[DESIGN_FIELDS[r]])
            ax.tick_params(labelsize=7)
            if r == nf - 1:
                ax.set_xlabel(AXIS_LABELS[DESIGN_FIELDS[c]])
    handles = [
        Line2D([], [], ls="", marker="o", color=colors[j], label=f"{names[j]} (weight {result.weights[j]:.2f})")
        for j in range(result.k)
    ]
    fig.legend(handles=handles, loc="upper right", title="cluster (x = scoop)", fontsize=9)
    pct = ", ".join(f"{w:.0%}" for w in result.weights)
    fig.suptitle(title or f"{result.k} clusters of {result.n} feasible designs (weights {pct})")
    return _save(fig, path)
