"""Design benchmarks (SPEC §6): quasi-static evaluation cost, GA time per pair, pool scaling (the GA's, and the
default design method's where it is another).

Figures are medians over object–wall pairs of the ``design`` set, taken evenly over its 300
pairs; ``scoop-gym bench --what design`` prints them with the machine. Every figure is for one
quasi-static index (``--quality``, GII by default): the force-aware ``force_margin`` solves a
linear program per design and costs more.
"""

from __future__ import annotations

import statistics
import tempfile
import time

import numpy as np

from scoop_gym.design.space import SPACE_DIM, from_unit_cube
from scoop_gym.grasp.quality import DEFAULT_QUALITY
from scoop_gym.grasp.topgrasp import TopGraspEvaluator
from scoop_gym.objects import resolve_objects

from .methods import default_method, method_settings
from .runner import design_pair, make_pairs, run_design


def _pairs(n: int, seed: int = 0):
    pairs = make_pairs(resolve_objects("design"), 6, seed)
    idx = np.unique(np.linspace(0, len(pairs) - 1, n).round().astype(int))
    return [pairs[i] for i in idx]


def bench_evaluator(hand: str, n_pairs: int, n_designs: int, quality: str = DEFAULT_QUALITY) -> dict:
    """Milliseconds per quasi-static evaluation: random designs with the plate turned parallel to the wall."""
    rng = np.random.default_rng(0)
    per_pair, feasible = [], []
    for pair in _pairs(n_pairs):
        evaluator = TopGraspEvaluator(hand, pair.obj, pair.wall_angle, quality=quality)
        X = from_unit_cube(rng.random((n_designs, SPACE_DIM)))
        X[:, 5] = pair.wall_angle + X[:, 4]  # aligned, as the GA's population becomes
        start = time.perf_counter()
        _, ok = evaluator.evaluate_batch(X)
        per_pair.append((time.perf_counter() - start) / n_designs * 1e3)
        feasible.append(float(ok.mean()))
    return {"hand": hand, "quality": quality, "pairs": len(per_pair), "designs_per_pair": n_designs,
            "ms_per_evaluation_median": statistics.median(per_pair), "ms_per_evaluation_max": max(per_pair),
            "feasible_fraction": statistics.mean(feasible)}


def bench_ga(hand: str, n_pairs: int, quality: str = DEFAULT_QUALITY) -> dict:
    """The GA of ``scoop-gym design --method ga --quality QUALITY`` on one core, per pair."""
    settings = method_settings(hand, "ga", quality=quality)
    rows = [design_pair(settings, pair) for pair in _pairs(n_pairs)]
    return {"hand": hand, "quality": quality, "pairs": len(rows),
            "seconds_per_pair_median": statistics.median(r["seconds"] for r in rows),
            "seconds_per_pair_max": max(r["seconds"] for r in rows),
            "generations_median": statistics.median(r["generations"] for r in rows),
            "generations_mean": statistics.mean(r["generations"] for r in rows),
            "evaluations_median": statistics.median(r["evaluations"] for r in rows),
            "ms_per_evaluation_median": statistics.median(r["seconds"] / r["evaluations"] * 1e3 for r in rows)}


def bench_design_pool(hand: str, n_pairs: int, workers: int = 2, quality: str = DEFAULT_QUALITY,
                      method: str | None = None) -> dict:
    """The same design run (first ``n_pairs`` pairs) on ``workers`` processes vs one, pool start-up included, with
    ``method`` (default: ``scoop-gym design``'s for the hand, :mod:`.methods`)."""
    method = default_method(hand) if method is None else method
    settings = method_settings(hand, method, quality=quality)
    objects = resolve_objects("design")
    times, rows = {}, []
    for w in (1, workers):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            rows = run_design(settings, objects, tmp, workers=w, limit=n_pairs)
            times[w] = time.perf_counter() - start
    speedup = times[1] / times[workers]
    return {"hand": hand, "quality": quality, "method": method, "pairs": n_pairs, "workers": workers,
            "serial_seconds": times[1], "pool_seconds": times[workers], "speedup": speedup,
            "seconds_per_pair_median": statistics.median(r["seconds"] for r in rows),
            "projected_300_pairs_minutes": 300 / n_pairs * times[workers] / 60}


def run(quick: bool = False, cores: int = 2, quality: str = DEFAULT_QUALITY) -> dict:
    """All design benchmarks for both hands with the quasi-static index ``quality``; prints a report and returns
    the figures."""
    n_eval, n_ga, n_pool = (6, 6, 8) if quick else (20, 20, 24)
    result = {"quality": quality, "evaluator": [], "ga": [], "pool": []}
    for hand in ("ssg", "softhand"):
        result["evaluator"].append(bench_evaluator(hand, n_eval, 100, quality))
        result["ga"].append(bench_ga(hand, n_ga, quality))
        if cores >= 2:  # the GA, and the hand's default method where that is another
            for method in dict.fromkeys(("ga", default_method(hand))):
                result["pool"].append(bench_design_pool(hand, n_pool, quality=quality, method=method))
    print(format_report(result))
    return result


def format_report(result: dict) -> str:
    quality = result.get("quality", "gii")  # result files written before --quality are GII's
    lines = [f"(d) quasi-static evaluation ({quality}), aligned random designs:"]
    for r in result["evaluator"]:
        lines.append(f"    {r['hand']:<8} {r['ms_per_evaluation_median']:.2f} ms median "
                     f"(max {r['ms_per_evaluation_max']:.2f}, {r['feasible_fraction']:.0%} feasible)")
    lines.append(f"(e) GA per object-wall pair ({quality}), one core (population 100, stall 3 generations / 1e-3):")
    for r in result["ga"]:
        lines.append(f"    {r['hand']:<8} {r['seconds_per_pair_median']:.2f} s median (max "
                     f"{r['seconds_per_pair_max']:.2f}), {r['generations_mean']:.1f} generations on average, "
                     f"{r['evaluations_median']:.0f} evaluations, {r['ms_per_evaluation_median']:.2f} ms each")
    for r in result["pool"]:
        lines.append(f"(f) {r['pairs']} {r['hand']} pairs, {r.get('method', 'ga')}: 1 worker "
                     f"{r['serial_seconds']:.1f} s, {r['workers']} workers {r['pool_seconds']:.1f} s -> "
                     f"speed-up {r['speedup']:.2f}x; 300 pairs ≈ {r['projected_300_pairs_minutes']:.1f} min")
    return "\n".join(lines)
