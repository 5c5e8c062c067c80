"""Statistics of trial outcomes: the Wilson interval of a success rate, per-condition summaries and their table."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # for the annotations only: this module needs none of the trial machinery
    from scoop_gym.trials.spec import TrialOutcome


def wilson_interval(successes: float, trials: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval (95 % for the default ``z``) of a success rate ``successes / trials``.

    SciPy's ``binomtest(k, n).proportion_ci(method="wilson")`` (no continuity correction) at the confidence level
    ``erf(z / sqrt(2))`` of ``z`` (0.9500042 for the 1.96 of the published tables). ``(0, 1)`` for no trials.
    ``successes`` may be a float holding a whole number (a measured rate times its trials); a fraction of a trial
    raises ``ValueError``, as do ``successes`` outside ``[0, trials]`` and a negative or fractional ``trials``.
    """
    from scipy.stats import binomtest  # scipy.stats takes ~0.3 s to import: only where an interval is wanted

    if trials != int(trials) or trials < 0:
        raise ValueError(f"trials must be a whole number >= 0, got {trials!r}")
    if trials == 0:
        return (0.0, 1.0)
    k = round(successes)
    if not abs(successes - k) <= 1e-9 * trials:  # round-off of a rate times its trials, e.g. 3 * (2 / 3)
        raise ValueError(f"successes must be a whole number of trials, got {successes!r}")
    ci = binomtest(int(k), int(trials)).proportion_ci(confidence_level=math.erf(z / math.sqrt(2)), method="wilson")
    return (float(ci.low), float(ci.high))


def summarize(outcomes: Sequence[TrialOutcome]) -> list[dict]:
    """JSON rows ``{hand, scoop, object, trials, successes, success_rate, failures, mean_steps, engine}`` per
    condition (and engine)."""
    groups: dict[tuple, list[TrialOutcome]] = {}
    for o in outcomes:
        groups.setdefault((o.hand, o.scoop, o.object, o.engine), []).append(o)
    rows = []
    for (hand, scoop, obj, engine), group in groups.items():
        successes = sum(o.success for o in group)
        failures = Counter(o.failure_reason for o in group if not o.success)
        rows.append({"hand": hand, "scoop": scoop, "object": obj, "trials": len(group), "successes": successes,
                     "success_rate": successes / len(group), "failures": dict(sorted(failures.items())),
                     "mean_steps": sum(o.steps for o in group) / len(group), "engine": engine})
    return rows


def _short(name: str, width: int) -> str:
    return name if len(name) <= width else name[: width - 1] + "~"


def format_table(rows: Sequence[dict]) -> str:
    """Success rates as a scoop × object table plus a per-scoop mean (rows of :func:`summarize`).

    Several hands in ``rows`` give one block per hand.
    """
    blocks = []
    hands = list(dict.fromkeys(r["hand"] for r in rows))
    for hand in hands:
        hand_rows = [r for r in rows if r["hand"] == hand]
        scoops = list(dict.fromkeys(r["scoop"] for r in hand_rows))
        objects = list(dict.fromkeys(r["object"] for r in hand_rows))
        rate = {(r["scoop"], r["object"]): r["success_rate"] for r in hand_rows}
        counts = {(r["scoop"], r["object"]): (r["successes"], r["trials"]) for r in hand_rows}
        col = max(5, min(12, max(len(o) for o in objects)))
        first = max(len(hand), *(len(s) for s in scoops))
        names = " ".join(f"{_short(o, col):>{col}}" for o in objects)
        header = f"{hand:<{first}} {names} {'mean':>{col}}"
        lines = [header, "-" * len(header)]
        for s in scoops:
            cells = [f"{rate[(s, o)]:>{col}.0%}" if (s, o) in rate else f"{'-':>{col}}" for o in objects]
            ok = sum(counts[(s, o)][0] for o in objects if (s, o) in counts)
            total = sum(counts[(s, o)][1] for o in objects if (s, o) in counts)
            mean = ok / total if total else float("nan")
            lines.append(f"{s:<{first}} " + " ".join(cells) + f" {mean:>{col}.0%}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


def spearman(a, b) -> float | None:
    """Spearman's ρ of two sequences, or None where it is undefined (fewer than 3 values, or one side constant)."""
    import numpy as np
    from scipy.stats import spearmanr  # imported here for the same reason as in wilson_interval

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(a) < 3 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return None
    return float(spearmanr(a, b).statistic)


def markdown_table(rows: Sequence[dict]) -> str:
    """Success rates of :func:`summarize` rows as a Markdown scoop × object table with a per-scoop mean (trials
    pooled), one hand: how docs/results.md shows them, rendered from the rows ``evaluate`` writes."""
    scoops = list(dict.fromkeys(r["scoop"] for r in rows))
    objects = list(dict.fromkeys(r["object"] for r in rows))
    cell = {(r["scoop"], r["object"]): r for r in rows}
    lines = ["| scoop | " + " | ".join(objects) + " | **mean** |", "|---" * (len(objects) + 2) + "|"]
    for s in scoops:
        mine = [cell[(s, o)] for o in objects if (s, o) in cell]
        mean = sum(r["successes"] for r in mine) / sum(r["trials"] for r in mine)
        cells = [f"{100 * cell[(s, o)]['success_rate']:.0f}%" if (s, o) in cell else "–" for o in objects]
        lines.append(f"| {s} | " + " | ".join(cells) + f" | **{100 * mean:.0f}%** |")
    return "\n".join(lines)


def rates_differ(successes_a: int, successes_b: int, trials: int, alpha: float = 0.05) -> bool:
    """Whether two success counts out of ``trials`` each differ at level ``alpha``: Fisher's exact test,
    two-sided (the engine agreement's per-cell test, docs/engines.md)."""
    from scipy.stats import fisher_exact  # imported here for the same reason as in wilson_interval

    a, b, n = int(successes_a), int(successes_b), int(trials)
    if not (0 <= a <= n and 0 <= b <= n):
        raise ValueError(f"successes must lie in [0, {n}], got {a} and {b}")
    return bool(fisher_exact([[a, n - a], [b, n - b]])[1] < alpha)
