"""Learning curves: training success over env steps per seed, their IQM over seeds with a 25–75 % band, plots.

A seed's curve is sampled at ``points`` env-step counts evenly spaced up to the budget: at each, the mean
success of the last ``window`` training episodes finished by then (the run's Monitor logs, all envs together;
None before the first episode). Success is the training env's (``success_key`` of the row's section: the
replayed dataset's draw for ``select``, the quasi-static ``feasible`` for ``design``), with the exploring policy.
Over seeds, each point gets the IQM (:func:`.stats.iqm`) and the 25th and 75th percentiles of the seeds that
have a value there.
"""

from __future__ import annotations

import io

import numpy as np

from .stats import iqm


def seed_curve(episodes: list[dict], success_key: str, budget: int, points: int = 100, window: int = 50) -> dict:
    """One seed's curve from its training episodes.

    Args:
        episodes: :func:`scoop_gym.agents.rl.train.read_monitor` rows, by end time (``steps``: env steps of all
            envs together at each episode's end).
        success_key: the Monitor column that says an episode succeeded.
        budget: the run's budget, env steps (the last point).
        points: sample points, evenly spaced in (0, budget] env steps (rounded; duplicates dropped).
        window: training episodes in each point's running mean.

    Returns:
        ``{"steps": [env steps], "success": [mean success in [0, 1], or None before the first episode]}``.
    """
    if points < 1 or window < 1 or budget < 1:
        raise ValueError(f"points, window and budget must be >= 1, got {points}, {window}, {budget}")
    grid = np.unique(np.linspace(budget / points, budget, points).round().astype(int))
    ends = np.array([e["steps"] for e in episodes], dtype=float)
    wins = np.array([1.0 if e.get(success_key) else 0.0 for e in episodes])
    success = []
    for g in grid:
        n = int(np.searchsorted(ends, g, side="right"))
        success.append(float(wins[max(0, n - window):n].mean()) if n else None)
    return {"steps": grid.tolist(), "success": success}


def aggregate(curves: list[dict]) -> dict:
    """IQM and 25–75 % band over seeds of curves sampled on the same steps."""
    if not curves:
        raise ValueError("no curves to aggregate")
    steps = curves[0]["steps"]
    if any(c["steps"] != steps for c in curves):
        raise ValueError("curves must be sampled at the same env steps")
    out = {"steps": steps, "iqm": [], "q25": [], "q75": [], "seeds": []}
    for i in range(len(steps)):
        vals = [c["success"][i] for c in curves if c["success"][i] is not None]
        out["seeds"].append(len(vals))
        if vals:
            q25, q75 = np.percentile(vals, [25, 75])
            out["iqm"].append(iqm(vals))
            out["q25"].append(float(q25))
            out["q75"].append(float(q75))
        else:
            for k in ("iqm", "q25", "q75"):
                out[k].append(None)
    return out


def plot_png(curves: list[dict], title: str) -> bytes:
    """One figure: each entry's IQM line and 25–75 % band, success rate against env steps.

    Args:
        curves: ``{"label", "steps", "iqm", "q25", "q75"}`` (optionally ``"success_key"``) per line, as
            :func:`aggregate` gives them with a label.
        title: the figure's title.

    Returns:
        The PNG file's bytes.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 3.6))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    keys = sorted({c.get("success_key", "success") for c in curves})
    for c in curves:
        x = np.array(c["steps"], dtype=float)
        y = np.array([np.nan if v is None else v for v in c["iqm"]], dtype=float)
        lo = np.array([np.nan if v is None else v for v in c["q25"]], dtype=float)
        hi = np.array([np.nan if v is None else v for v in c["q75"]], dtype=float)
        # Lines that count success differently (feasible, rollout_success) say which in the legend.
        label = c["label"] if len(keys) < 2 else f"{c['label']} ({c.get('success_key', 'success')})"
        (line,) = ax.plot(x, y, label=label)
        ax.fill_between(x, lo, hi, color=line.get_color(), alpha=0.2, linewidth=0)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("env steps")
    ax.set_ylabel(f"training {keys[0] if len(keys) == 1 else 'success'}\n(IQM over seeds)")
    ax.set_title(title, fontsize=9)
    if curves:
        ax.legend(loc="best", fontsize=7)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return buf.getvalue()
