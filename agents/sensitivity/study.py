"""The sensitivity study: every stated parameter at its low, default and high settings, one at a time, and the
headline conclusions re-measured at each (:mod:`.measure`), labelled robust or depending on what flips them.

Resumable: each (setting, hand) is appended to ``OUT.jsonl`` beside the results file as it ends, with the GA
designs it used; a rerun measures only what is missing. Rows of another physics version, dependency set, engine
or budget are not reused. The results file (``OUT``) holds one row per parameter × setting × conclusion.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np

from scoop_gym.atomic import atomic_write_json
from scoop_gym.jsonl import appender, read_jsonl
from scoop_gym.provenance import result_stamp
from scoop_gym.sim.settings import PHYSICS_VERSION

from . import measure
from .measure import FULL, QUICK, Budget
from .parameters import HAND_NAMES, PARAMETERS, StatedParameter, Variant, default_variant
from .report import COUNTS, page, tornado_plots

CONCLUSIONS: dict[str, tuple[str, str]] = {
    "softhand_best_minus_none": ("softhand", "the SoftHand's best Table I scoop minus no scoop, success rate"),
    "ssg_designs_minus_os": ("ssg", "the SSG's per-pair GA designs minus OS on the study's pairs, success rate"),
    "ssg_best_minus_os": ("ssg", "the SSG's best Table I scoop minus OS, success rate"),
    "ssg_catalog_minus_os": ("ssg", "the designed SSG catalog minus OS on the small set, success rate"),
    "ssg_objective_rho": ("ssg", "Spearman ρ of the objective and dynamic success, feasible designs (SSG)"),
    "softhand_objective_rho": ("softhand", "Spearman ρ of the objective and dynamic success, feasible designs "
                                           "(SoftHand)"),
    "ssg_k": ("ssg", "scoops BIC keeps for the SSG's designs (median over EM seeds, range)"),
    "softhand_k": ("softhand", "scoops BIC keeps for the SoftHand's designs (median over EM seeds, range)"),
}
"""Each conclusion's hand and what it says."""



def settings(parameters: tuple[StatedParameter, ...] = PARAMETERS) -> list[tuple[StatedParameter | None, float]]:
    """The default (``None``) first, then each parameter's other values."""
    return [(None, float("nan"))] + [(p, v) for p in parameters for v in p.values if v != p.default]


def _key(parameter: str, value: float, hand: str, budget: Budget, engine: str) -> str:
    text = json.dumps([parameter, value, hand, dataclasses.asdict(budget), engine, result_stamp(engine)],
                      sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def measure_hand(hand: str, variant: Variant, budget: Budget, engine: str, workers: int, designs: list[dict] | None,
                 seed: int = 0) -> tuple[dict, list[dict]]:
    """Every conclusion of ``hand`` under ``variant``; ``designs`` reuses a design run (a parameter the
    quasi-static evaluator does not see). Returns the conclusions and the designs used."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, HAND_NAMES.index(hand)]))
    spec, randomization = variant.hands[hand], variant.randomization
    out = {}
    table = measure.table_conclusion(hand, spec, budget, randomization, engine, workers, rng)
    out["softhand_best_minus_none" if hand == "softhand" else "ssg_best_minus_os"] = table
    rows = designs if designs is not None else measure.design_run(spec, budget, workers)
    pairs = measure.designs_and_rho(hand, spec, rows, budget, randomization, engine, workers, rng)
    out[f"{hand}_objective_rho"] = pairs["objective_rho"]
    k, catalog = measure.bic_k(rows, budget)
    out[f"{hand}_k"] = k
    if hand == "ssg":
        out["ssg_designs_minus_os"] = pairs["designs_minus_reference"]
        out["ssg_catalog_minus_os"] = measure.catalog_conclusion(spec, catalog, budget, randomization, engine,
                                                                 workers, rng) if catalog else \
            {"value": None, "low": None, "high": None, "n": 0, "k": 0}
    return out, rows


def run_study(out: str | os.PathLike, quick: bool = False, engine: str = "mujoco", workers: int = 1,
              progress: bool = False, parameters: tuple[StatedParameter, ...] = PARAMETERS,
              budget: Budget | None = None) -> dict:
    """Run (or resume) the study and write ``out`` (JSON), its tornado plots and its Markdown report.

    Args:
        out: the results file; ``OUT.jsonl`` (the resumable log), ``OUT`` minus ``.json`` + ``-CONCLUSION.png``
            (tornado plots) and ``.md`` (the report) go beside it.
        quick: tiny budgets (:data:`~.measure.QUICK`, a few minutes on 2 cores) instead of :data:`~.measure.FULL`.
        engine: the trials' engine (``"mujoco"`` by default: the engine agreement permits it, docs/engines.md).
        workers: processes for the trials and the GA.
        progress: a progress bar over the (setting, hand) measurements.
        parameters: the stated parameters varied (default: all).
        budget: overrides the quick or full budget.
    """
    from scoop_gym.sim import check_engine

    engine = check_engine(engine)
    budget = budget or (QUICK if quick else FULL)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    log = out.with_name(out.name + "l") if out.suffix == ".json" else out.with_suffix(".jsonl")
    done = {row["key"]: row for row in read_jsonl(log, "key")}
    todo = [(p, v, hand) for p, v in settings(parameters) for hand in (HAND_NAMES if p is None else p.hands)]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(todo), desc="sensitivity", unit="setting")
    start = time.perf_counter()
    try:
        with appender(log) as append:
            for p, value, hand in todo:
                name = "default" if p is None else p.name
                key = _key(name, value, hand, budget, engine)
                if key not in done:
                    variant = default_variant() if p is None else p.apply(value)
                    reuse = None
                    if p is not None and not p.designs:  # the GA sees nothing of it: the default's designs
                        reuse = done[_key("default", float("nan"), hand, budget, engine)]["designs"]
                    conclusions, rows = measure_hand(hand, variant, budget, engine, workers, reuse)
                    row = {"key": key, "parameter": name, "value": None if p is None else value, "hand": hand,
                           "conclusions": conclusions, "designs": [_compact(r) for r in rows]}
                    append(row)
                    done[key] = row
                if bar:
                    bar.update()
    finally:
        if bar:
            bar.close()
    result = assemble(done, parameters, budget, engine, quick)
    result["seconds"] = time.perf_counter() - start
    result["flat_directions"] = {}
    shipped = default_variant()
    for hand in HAND_NAMES:
        rows = done[_key("default", float("nan"), hand, budget, engine)]["designs"]
        result["flat_directions"][hand] = measure.flat_directions(hand, shipped.hands[hand], rows, budget,
                                                                  shipped.randomization, engine, workers)
    result["plots"] = tornado_plots(result, out)
    atomic_write_json(out, result)
    out.with_suffix(".md").write_text(page(result), encoding="utf-8")
    return result


def _compact(row: dict) -> dict:
    keep = ("pair", "index", "object", "wall_angle", "dx", "dy", "length", "width", "gamma_s", "gamma_h",
            "objective", "feasible", "hand")
    return {k: row[k] for k in keep}


def assemble(done: dict, parameters, budget: Budget, engine: str, quick: bool) -> dict:
    """The results file: one row per parameter × setting × conclusion, the defaults' values, and the labels."""
    rows = []
    defaults = {}
    for key_row in done.values():
        if key_row["parameter"] == "default":
            defaults.update(key_row["conclusions"])
    for p in parameters:
        for value in p.values:
            for hand in p.hands:
                if value == p.default:
                    conclusions = {c: v for c, v in defaults.items() if CONCLUSIONS[c][0] == hand}
                else:
                    key = _key(p.name, value, hand, budget, engine)
                    if key not in done:
                        continue
                    conclusions = done[key]["conclusions"]
                for name, measured in conclusions.items():
                    rows.append({"parameter": p.name, "unit": p.unit, "value": value, "default": value == p.default,
                                 "conclusion": name, "hand": hand, "estimate": measured["value"],
                                 "low": measured.get("low"), "high": measured.get("high"), "n": measured.get("n"),
                                 "detail": {k: v for k, v in measured.items()
                                            if k not in ("value", "low", "high", "n")}})
    return {"physics_version": PHYSICS_VERSION, "stamp": result_stamp(engine), "engine": engine, "quick": quick,
            "budget": dataclasses.asdict(budget),
            "parameters": [{"name": p.name, "hands": list(p.hands), "unit": p.unit, "default": p.default,
                            "values": list(p.values), "reason": p.reason, "designs": p.designs} for p in parameters],
            "conclusions": {name: {"hand": hand, "what": what} for name, (hand, what) in CONCLUSIONS.items()},
            "defaults": defaults, "rows": rows, "labels": labels(rows, defaults)}


def _clear(measured: dict) -> bool:
    """Whether an interval lies clear of zero."""
    return measured.get("low") is not None and measured.get("high") is not None and \
        (measured["low"] > 0 or measured["high"] < 0)


def labels(rows: list[dict], defaults: dict) -> dict:
    """Per conclusion: ``robust`` (same sign and an interval clear of zero at every setting; for a count, the same
    count at every setting), ``depends`` with the parameters (and settings) that break it, or ``inconclusive``
    where the default's own interval includes zero (then ``on`` lists the settings where it clears)."""
    out = {}
    for name in CONCLUSIONS:
        if name not in defaults:
            continue
        mine = [r for r in rows if r["conclusion"] == name and not r["default"]]
        base = defaults[name]
        value = base.get("value")
        if name in COUNTS or value is None:
            breaks = [r for r in mine if r["estimate"] != value]
            label = "robust" if not breaks else "depends"
        elif not _clear(base):
            breaks = [r for r in mine if r["estimate"] is not None and _clear({"low": r["low"], "high": r["high"]})]
            label = "inconclusive"
        else:
            sign = np.sign(value)
            breaks = [r for r in mine if r["estimate"] is None or np.sign(r["estimate"]) != sign
                      or not _clear({"low": r["low"], "high": r["high"]})]
            label = "robust" if not breaks else "depends"
        out[name] = {"label": label, "on": sorted({b["parameter"] for b in breaks}),
                     "breaks": [{k: b[k] for k in ("parameter", "value", "estimate", "low", "high")} for b in breaks],
                     "default": value, "default_low": base.get("low"), "default_high": base.get("high")}
    return out
