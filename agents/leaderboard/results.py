"""``results.json`` from the records of a plan's units: one row per policy × hand × track × engine.

A row's scores are its seeds' scores on each split (the mean of the split's per-episode or per-pair
``values``), in seed order; the first split is the row's own score (its fields are also at the top of the row),
the others are columns (``control``'s held-out objects). Statistics: :func:`.stats.summary` (IQM, mean, their
stratified-bootstrap intervals, and the probability of improvement over the track's reference row on the same
hand, engine and split), with the protocol's resamples and confidence, seeded 0. Each row carries the
provenance of its results: physics version, engine (and MuJoCo model version), the dependency set that made
them and the lock's id.
"""

from __future__ import annotations

import hashlib
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from scoop_gym import provenance
from scoop_gym.stats import wilson_interval

from . import stats
from .curves import aggregate
from .manifest import Plan, Unit

SCHEMA = 1
CURVES_DIR = "curves"


def _groups(units: list[Unit]) -> dict[tuple, list[Unit]]:
    groups: dict[tuple, list[Unit]] = {}
    for u in units:
        if u.kind != "artifact":
            groups.setdefault((u.track, u.row, u.hand, u.engine), []).append(u)
    return groups


def seed_scores(records: list[dict]) -> dict[str, list[float]]:
    """``{split: [score of each record]}``: a record's score is the mean of its split's values."""
    return {s: [float(np.mean(r["splits"][s]["values"])) for r in records] for s in records[0]["splits"]}


def _pooled_interval(records: list[dict], split: str) -> list[float]:
    """Wilson interval of all episodes (or design trials) of the row's seeds pooled."""
    per = records[0]["splits"][split].get("trials_per_pair", 1)
    values = np.concatenate([r["splits"][split]["values"] for r in records])
    return list(wilson_interval(round(float(values.sum()) * per), len(values) * per))


def best_learned(plan: Plan, records: dict[str, dict]) -> dict[tuple[str, str], str]:
    """``{(track, hand): row id}`` of the learned row with the highest IQM on its first split, primary engine."""
    best: dict[tuple[str, str], tuple[float, str]] = {}
    for (track, row, hand, engine), units in _groups(plan.units).items():
        if engine != plan.engine or units[0].kind != "learned" or any(u.key not in records for u in units):
            continue
        scores = next(iter(seed_scores([records[u.key] for u in units]).values()))
        value = stats.iqm(scores)
        if (track, hand) not in best or value > best[(track, hand)][0]:  # ties: the manifest's first row
            best[(track, hand)] = (value, row)
    return {k: v[1] for k, v in best.items()}


def _row(plan: Plan, units: list[Unit], records: list[dict], scores: dict, reference: dict | None,
         deps: dict, best: bool) -> dict:
    p = plan.protocol
    rec = records[0]
    spec = rec["spec"] if rec["kind"] != "transfer" else rec["source_spec"]
    cfg = spec["row"]
    stamp = rec["spec"]["stamp"]
    splits = {}
    for split, values in scores.items():
        ref = None if reference is None else reference.get(split)
        splits[split] = {"scores": values, "episodes_per_seed": len(rec["splits"][split]["values"]),
                         **stats.summary(values, ref, int(p["bootstrap_reps"]), int(p["poi_reps"]),
                                         float(p["confidence"])),
                         "pooled_ci95": _pooled_interval(records, split)}
    primary = next(iter(splits))
    trained = [r["train"]["env_steps"] for r in records if "train" in r]
    row = {"track": units[0].track, "env_id": spec["env_id"], "policy": units[0].row, "label": cfg["label"],
           "kind": cfg["kind"], "algo": cfg.get("algo"), "hand": units[0].hand, "engine": units[0].engine,
           "trained_on": rec.get("trained_on") or (units[0].engine if cfg["kind"] == "learned" else None),
           "best_learned": best,
           "physics_version": stamp["physics_version"], "mujoco_model_version": stamp.get("mujoco_model_version"),
           "dependencies": stamp["dependencies"], "lock_id": deps["lock"], "locked": deps["locked"],
           "seeds": [u.seed for u in units], "reference": plan.manifest["tracks"][units[0].track]["reference"],
           "split": primary, **{k: v for k, v in splits[primary].items()}, "splits": splits,
           "budget_env_steps": int(cfg.get("steps") or 0),
           "env_steps": float(np.mean(trained)) if trained else 0.0,
           "wall_seconds": float(np.mean([r["wall_seconds"] for r in records])),
           "wall_seconds_total": float(np.sum([r["wall_seconds"] for r in records])),
           "units": [u.key for u in units]}
    if units[0].track == "design":
        h = [r["splits"][primary] for r in records]
        row["cost"] = {"evaluations_per_pair": float(np.mean([s["evaluations_per_pair"] for s in h])),
                       "trials_per_pair": float(np.mean([s.get("design_trials_per_pair", 0.0) for s in h])),
                       "seconds_per_pair": float(np.mean([s["design_seconds_per_pair"] for s in h]))}
        # Rollouts while designing (trials per pair), or in training (an amortized designer's rollout reward).
        objective = ((cfg.get("hyperparams") or {}).get("env_kwargs") or {}).get("objective")
        row["uses_rollouts"] = row["cost"]["trials_per_pair"] > 0 or objective == "rollout"
    return row


def headroom(rows: list[dict], engine: str) -> list[dict]:
    """Per track and hand on ``engine``, on each row's first split: the best reference row (highest IQM; the
    oracle where the track has one) against the best learned row, both with their IQM intervals, and the learned
    rows that beat the track's reference, those whose probability of improvement over it has its whole
    interval above one half."""
    out = []
    keys = dict.fromkeys((r["track"], r["hand"]) for r in rows if r["engine"] == engine)  # in the rows' order
    for track, hand in keys:
        mine = [r for r in rows if r["track"] == track and r["hand"] == hand and r["engine"] == engine]
        references = [r for r in mine if r["kind"] == "reference"]
        learned = [r for r in mine if r["kind"] == "learned"]
        if not references or not learned:
            continue

        def brief(r: dict) -> dict:
            return {"policy": r["policy"], "label": r["label"], "iqm": r["iqm"], "iqm_ci95": r["iqm_ci95"]}

        reference = max(references, key=lambda r: r["iqm"])  # ties: the manifest's first
        best = next((r for r in learned if r["best_learned"]), max(learned, key=lambda r: r["iqm"]))
        beating = [r["policy"] for r in learned
                   if r["p_improvement_ci95"] is not None and r["p_improvement_ci95"][0] > 0.5]
        out.append({"track": track, "hand": hand, "engine": engine, "split": best["split"],
                    "reference": mine[0]["reference"], "best_reference": brief(reference),
                    "best_learned": brief(best), "gap": reference["iqm"] - best["iqm"],
                    "learned_beating_reference": beating})
    return out


DESIGN_COST_LIMIT = 5.0
"""Issue 24's rule: a design method that runs trials becomes ``scoop-gym design``'s default if its designs beat the
quasi-static GA's in dynamics at no more than this many times the GA's seconds per pair."""


def design_verdict(rows: list[dict], engine: str, baseline: str = "ga", poi_reps: int = 2000,
                   confidence: float = 0.95) -> list[dict]:
    """Per hand on ``engine``: each design method that uses rollouts (trials while designing, or an amortized
    designer trained on the rollout reward: the row's ``uses_rollouts``) against ``baseline`` (the GA on the
    quasi-static objective, the design track's ``method_baseline``; not the track's reference, the hand's original
    scoop): its IQM, its probability of improvement over the GA with the interval (``poi_reps`` resamples at
    ``confidence``, on the same held-out pairs), and its seconds per pair over the GA's; it qualifies if it beats
    the GA (the whole interval above one half) within
    :data:`DESIGN_COST_LIMIT`. ``default``: the qualifying method with the highest IQM among those ``scoop-gym
    design`` runs (``design_method``: a method of :data:`scoop_gym.agents.design.methods.METHODS`), or None (the GA
    stays). An amortized designer is shown but cannot be the default: it is a trained policy, not a per-pair
    method, and its seconds per pair leave out its training (``training_seconds``, per seed)."""
    from scoop_gym.agents.design.methods import METHODS

    out = []
    design = [r for r in rows if r["track"] == "design" and r["engine"] == engine]
    for hand in dict.fromkeys(r["hand"] for r in design):
        mine = {r["policy"]: r for r in design if r["hand"] == hand}
        ga = mine.get(baseline)
        if ga is None:
            continue
        ga_cost = ga["cost"]["seconds_per_pair"]
        candidates = []
        for r in mine.values():
            if not r.get("uses_rollouts"):
                continue
            ratio = r["cost"]["seconds_per_pair"] / ga_cost if ga_cost > 0 else float("inf")
            p = stats.probability_of_improvement(r["scores"], ga["scores"])
            ci = list(stats.probability_of_improvement_ci(r["scores"], ga["scores"], poi_reps, confidence))
            beats = ci[0] > 0.5
            candidates.append({"policy": r["policy"], "label": r["label"], "kind": r["kind"], "iqm": r["iqm"],
                               "iqm_ci95": r["iqm_ci95"], "p_improvement": p, "p_improvement_ci95": ci,
                               "seconds_per_pair": r["cost"]["seconds_per_pair"], "cost_ratio": ratio,
                               "training_seconds": r["wall_seconds"] if r["kind"] == "learned" else None,
                               "beats": beats, "qualifies": beats and ratio <= DESIGN_COST_LIMIT,
                               "design_method": r["policy"] in METHODS})
        qualifying = [c for c in candidates if c["qualifies"] and c["design_method"]]
        out.append({"hand": hand, "engine": engine, "reference": baseline, "reference_iqm": ga["iqm"],
                    "reference_iqm_ci95": ga["iqm_ci95"], "reference_seconds_per_pair": ga_cost,
                    "cost_limit": DESIGN_COST_LIMIT, "candidates": candidates,
                    "default": max(qualifying, key=lambda c: c["iqm"])["policy"] if qualifying else None})
    return out


def build_results(plan: Plan, records: dict[str, dict], transfers: list[Unit]) -> dict:
    """The results of a finished plan (every unit and transfer unit has its record)."""
    units = plan.units + transfers
    groups = _groups(units)
    recs = {g: [records[u.key] for u in us] for g, us in groups.items()}
    for rs in recs.values():
        for r in rs:
            if r["kind"] == "transfer":
                r["source_spec"] = records[r["source"]]["spec"]
    scores = {g: seed_scores(rs) for g, rs in recs.items()}
    best = best_learned(plan, records)
    deps = provenance.describe()
    rows, curves = [], []
    for g, us in groups.items():
        track, row, hand, engine = g
        reference = scores.get((track, plan.manifest["tracks"][track]["reference"], hand, engine))
        out = _row(plan, us, recs[g], scores[g], reference, deps, best.get((track, hand)) == row)
        if all("curve" in r for r in recs[g]) and engine == plan.engine:
            name = f"{track}-{hand}-{engine}.png"
            out["curve_png"] = f"{CURVES_DIR}/{name}"
            curves.append({"track": track, "hand": hand, "engine": engine, "policy": row, "label": out["label"],
                           "png": out["curve_png"], "window": int(plan.protocol["curve_window"]),
                           "success_key": recs[g][0]["train"]["success_key"],
                           **aggregate([r["curve"] for r in recs[g]])})
        rows.append(out)
    for r in recs.values():
        for rec in r:
            rec.pop("source_spec", None)
    text = Path(plan.manifest["path"]).read_bytes()
    protocol = {k: v for k, v in plan.protocol.items() if k != "overrides"}
    return {"schema": SCHEMA, "quick": plan.quick, "manifest": plan.manifest["path"],
            "manifest_sha256": hashlib.sha256(text).hexdigest()[:16], "protocol": protocol,
            "quick_overrides": plan.protocol.get("overrides"), "engines": plan.engines, "tracks": plan.tracks,
            "hands": plan.hands, "stamps": {e: provenance.result_stamp(e) for e in plan.engines},
            "provenance": deps, "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "rows": rows, "curves": curves, "skipped": plan.skipped,
            "headroom": headroom(rows, plan.engine),
            "design_verdict": design_verdict(rows, plan.engine, plan.manifest["tracks"]["design"]["method_baseline"],
                                             int(plan.protocol["poi_reps"]), float(plan.protocol["confidence"]))
            if "design" in plan.tracks else [],
            # Every unit's own wall time summed: the run's cost in worker time, whatever the sessions and pauses
            # between them (a unit's time is from its start to its record, on one worker).
            "cost": {"units": len(units), "worker_seconds": float(sum(records[u.key]["wall_seconds"]
                                                                       for u in units)),
                     "paused_seconds_left_out": float(sum(records[u.key].get("paused_seconds", 0.0)
                                                          for u in units))}}
