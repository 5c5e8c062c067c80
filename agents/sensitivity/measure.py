"""The headline conclusions, re-measured for one setting of the stated parameters.

Each conclusion is a number with a 95 % interval:

- ``softhand_best_minus_none``: the SoftHand's best Table I scoop (2A–2D, the best mean on these scenes) minus no
  scoop, success rate on the ``training`` objects.
- ``ssg_best_minus_os``: the SSG's best Table I scoop (1A–1C) minus its original scoop OS, the same scenes.
- ``ssg_designs_minus_os``: the SSG's per-pair GA designs minus OS on the study's object–wall pairs (pairs drawn
  evenly from the ``design`` set's, as the fidelity study draws them; each pair's scenes seeded alike).
- ``ssg_catalog_minus_os``: the designed SSG catalog (GMM + BIC over the GA designs of the design set) minus OS on
  the ``small`` set, each object given the catalog scoop that did best on it (an upper bound on what a selector
  achieves with that catalog).
- ``<hand>_objective_rho``: Spearman's ρ of the quasi-static objective and dynamic success over the feasible
  designs of the pairs (each pair's GA design and random designs).
- ``<hand>_k``: the number of scoops BIC keeps for the hand's GA designs of the design set, median over EM
  seeds, with their range.

Differences of success rates are paired (every scoop meets the same scenes) and their intervals are percentile
bootstraps over scenes; ρ's over pairs. :func:`flat_directions` probes the objective around the GA's optima.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoop_gym.design import CATALOGS, DESIGN_FIELDS, ScoopDesign
from scoop_gym.design.space import SPACE_DIM, from_unit_cube, scoop_of, to_unit_cube
from scoop_gym.grasp.topgrasp import TopGraspEvaluator
from scoop_gym.objects import resolve_objects
from scoop_gym.parallel import run_tasks
from scoop_gym.stats import spearman
from scoop_gym.trials import TrialSpec, run_specs

from ..cluster.gmm import cluster_designs, result_designs, scoop_names
from ..design.runner import DesignSettings, _design_task, make_pairs


@dataclass(frozen=True)
class Budget:
    """How much each conclusion is measured with.

    Attributes:
        table_objects: objects of the Table I comparisons (a set name or a comma list).
        angles: wall angles per object, evenly spaced (rad), in the Table I and catalog comparisons.
        seeds: randomized trials per (object, angle, scoop).
        design_objects: objects whose pairs the GA designs (``design`` set, as the pipeline).
        orientations: wall angles per design object.
        pairs: pairs (of those) that the designs are tried on dynamically.
        pair_seeds: trials per (pair, design).
        random_designs: uniformly random designs per pair, beside the GA's, for ρ.
        catalog_objects: objects of the catalog comparison.
        em_seeds: EM seeds of the BIC choice.
        kmax: largest K tried.
        population, stall_generations: the GA's (the design runs' defaults: 100 and 3).
        bootstrap: resamples of each interval.
    """

    table_objects: str = "training"
    angles: int = 2
    seeds: int = 3
    design_objects: str = "design"
    orientations: int = 6
    pairs: int = 40
    pair_seeds: int = 3
    random_designs: int = 2
    catalog_objects: str = "small"
    em_seeds: tuple[int, ...] = (0, 1, 2, 3, 4, 5)
    kmax: int = 8
    population: int = 100
    stall_generations: int = 3
    bootstrap: int = 2000


FULL = Budget()
QUICK = Budget(table_objects="tea_box,coffee_mug", angles=1, seeds=1, design_objects="tea_box,coffee_mug,drink_can",
               orientations=2, pairs=3, pair_seeds=1, random_designs=1, catalog_objects="fork,cd_jewel_case",
               em_seeds=(0, 1), kmax=3, population=16, stall_generations=1, bootstrap=200)

TABLE_SCOOPS = {"ssg": ("OS", "1A", "1B", "1C"), "softhand": ("none", "2A", "2B", "2C", "2D")}
REFERENCE = {"ssg": "OS", "softhand": "none"}


def interval(values: np.ndarray, rng: np.random.Generator, resamples: int) -> tuple[float, float, float]:
    """Mean of ``values`` (one per scene) and its 95 % percentile-bootstrap interval."""
    values = np.asarray(values, dtype=float)
    means = values[rng.integers(0, len(values), size=(resamples, len(values)))].mean(axis=1)
    return float(values.mean()), float(np.quantile(means, 0.025)), float(np.quantile(means, 0.975))


def _angles(n: int) -> list[float]:
    return [2.0 * math.pi * k / n for k in range(n)]


def _scene_trials(spec, scoops: dict[str, ScoopDesign | None], objects, budget: Budget, randomization, engine: str,
                  workers: int) -> dict[str, np.ndarray]:
    """Success (0/1) per scene for each scoop: the same scenes (object × angle × seed) for every scoop."""
    specs = [TrialSpec(spec, name, design, obj, k, angle, None, randomization, engine=engine)
             for name, design in scoops.items() for obj in objects for angle in _angles(budget.angles)
             for k in range(budget.seeds)]
    outcomes = run_specs(specs, workers=workers)
    n = len(outcomes) // len(scoops)
    return {name: np.array([o.success for o in outcomes[i * n:(i + 1) * n]], dtype=float)
            for i, name in enumerate(scoops)}


def table_conclusion(hand: str, spec, budget: Budget, randomization, engine: str, workers: int,
                     rng: np.random.Generator) -> dict:
    """The hand's best Table I scoop minus its reference (OS or none) on the table objects."""
    catalog = CATALOGS[hand]
    scoops = {name: (None if name == "none" else catalog[name]) for name in TABLE_SCOOPS[hand]}
    success = _scene_trials(spec, scoops, resolve_objects(budget.table_objects), budget, randomization, engine,
                            workers)
    reference = REFERENCE[hand]
    candidates = [name for name in scoops if name != reference]
    best = max(candidates, key=lambda name: (success[name].mean(), name))
    value, low, high = interval(success[best] - success[reference], rng, budget.bootstrap)
    return {"value": value, "low": low, "high": high, "n": int(len(success[best])), "best": best,
            "rates": {name: float(s.mean()) for name, s in success.items()}}


def design_run(spec, budget: Budget, workers: int) -> list[dict]:
    """The GA's designs of every pair of the design objects, in pair order (rows as ``designs.jsonl``'s)."""
    settings = DesignSettings(hand=spec, population=budget.population, stall_generations=budget.stall_generations,
                              orientations=budget.orientations)
    pairs = make_pairs(resolve_objects(budget.design_objects), budget.orientations, settings.seed)
    rows: list = [None] * len(pairs)
    for i, row in run_tasks(_design_task, [(settings, p, None) for p in pairs], workers):
        rows[i] = {**row, "hand": spec.name}
    return rows


def study_pairs(rows: list[dict], budget: Budget) -> list[dict]:
    """``budget.pairs`` rows evenly spread over the design run (the fidelity study's rule)."""
    idx = np.unique(np.linspace(0, len(rows) - 1, min(budget.pairs, len(rows))).round().astype(int))
    return [rows[i] for i in idx]


def _design_of(row: dict) -> ScoopDesign:
    return ScoopDesign(**{k: row[k] for k in DESIGN_FIELDS}, name="designed")


def _pair_trials(spec, pair_designs: list[tuple[dict, str, ScoopDesign | None]], budget: Budget, randomization,
                 engine: str, workers: int) -> np.ndarray:
    """Success per (design, seed): each design on its pair (object yaw 0, wall at the pair's angle)."""
    objects = {o.name: o for o in resolve_objects(budget.design_objects)}
    specs = [TrialSpec(spec, name, design, objects[row["object"]], k, float(row["wall_angle"]), None, randomization,
                       object_yaw=0.0, engine=engine)
             for row, name, design in pair_designs for k in range(budget.pair_seeds)]
    outcomes = run_specs(specs, workers=workers)
    return np.array([o.success for o in outcomes], dtype=float).reshape(len(pair_designs), budget.pair_seeds)


def designs_and_rho(hand: str, spec, rows: list[dict], budget: Budget, randomization, engine: str, workers: int,
                    rng: np.random.Generator) -> dict:
    """GA designs against the reference on the study's pairs (SSG: OS) and the objective's feasible ρ."""
    pairs = study_pairs(rows, budget)
    objects = {o.name: o for o in resolve_objects(budget.design_objects)}
    reference = CATALOGS[hand].get(REFERENCE[hand]) if REFERENCE[hand] != "none" else None
    entries = []  # (row, source, design, objective, feasible)
    for row in pairs:
        evaluator = TopGraspEvaluator(spec, objects[row["object"]], float(row["wall_angle"]))
        entries.append((row, "designed", _design_of(row), float(row["objective"]), bool(row["feasible"])))
        draw = np.random.default_rng(np.random.SeedSequence([int(row["index"]), 7]))
        for r in range(budget.random_designs):
            x = from_unit_cube(draw.random(SPACE_DIM))
            verdict = evaluator.evaluate(x)
            entries.append((row, f"random-{r}", scoop_of(x), float(verdict.objective), bool(verdict.feasible)))
        entries.append((row, REFERENCE[hand], reference, None, None))
    success = _pair_trials(spec, [(row, name, design) for row, name, design, *_ in entries], budget, randomization,
                           engine, workers)
    rates = success.mean(axis=1)
    by_source = {}
    for (_, source, *_), s in zip(entries, success, strict=True):
        by_source.setdefault(source, []).append(s)
    designed = np.concatenate(by_source["designed"])
    ref = np.concatenate(by_source[REFERENCE[hand]])
    diff = interval(designed - ref, rng, budget.bootstrap)
    scored = [(row["pair"], objective, rate) for (row, _, _, objective, feasible), rate
              in zip(entries, rates, strict=True) if objective is not None and feasible]
    rho = _rho_interval(scored, rng, budget.bootstrap)
    return {"designs_minus_reference": {"value": diff[0], "low": diff[1], "high": diff[2], "n": int(len(designed)),
                                        "pairs": len(pairs), "reference": REFERENCE[hand],
                                        "designed_rate": float(designed.mean()), "reference_rate": float(ref.mean())},
            "objective_rho": rho}


def _rho_interval(scored: list[tuple[str, float, float]], rng: np.random.Generator, resamples: int) -> dict:
    """ρ of objective and success over feasible designs, with a bootstrap over pairs (designs of a pair together)."""
    if not scored:
        return {"value": None, "low": None, "high": None, "n": 0}
    groups: dict[str, list] = {}
    for key, objective, rate in scored:
        groups.setdefault(key, []).append((objective, rate))
    keys = list(groups)
    value = spearman([s[1] for s in scored], [s[2] for s in scored])
    draws = []
    for _ in range(resamples):
        chosen = [groups[keys[i]] for i in rng.integers(0, len(keys), len(keys))]
        flat = [x for g in chosen for x in g]
        r = spearman([x[0] for x in flat], [x[1] for x in flat])
        if r is not None:
            draws.append(r)
    low, high = (float(np.quantile(draws, 0.025)), float(np.quantile(draws, 0.975))) if draws else (None, None)
    return {"value": value, "low": low, "high": high, "n": len(scored)}


def bic_k(rows: list[dict], budget: Budget) -> tuple[dict, list[ScoopDesign]]:
    """K kept by BIC over the feasible GA designs, per EM seed, and the catalog of the first seed."""
    X = np.array([[row[k] for k in DESIGN_FIELDS] for row in rows if row["feasible"]], dtype=float)
    if len(np.unique(X, axis=0)) < 2:
        return {"value": float(len(X) > 0), "low": None, "high": None, "n": int(len(X)), "by_seed": {}}, []
    ks = {}
    catalog: list[ScoopDesign] = []
    for seed in budget.em_seeds:
        result = cluster_designs(X, kmax=budget.kmax, seed=seed)
        ks[seed] = int(result.k)
        if not catalog:
            catalog, _ = result_designs(result, scoop_names(rows[0]["hand"], result.k))
    values = sorted(ks.values())
    return ({"value": float(np.median(values)), "low": float(values[0]), "high": float(values[-1]),
             "n": int(len(X)), "by_seed": {str(s): k for s, k in ks.items()}}, catalog)


def catalog_conclusion(spec, catalog: list[ScoopDesign], budget: Budget, randomization, engine: str, workers: int,
                       rng: np.random.Generator) -> dict:
    """The designed SSG catalog (each object given its best catalog scoop) minus OS on the catalog objects."""
    objects = resolve_objects(budget.catalog_objects)
    scoops = {d.name: d for d in catalog}
    scoops["OS"] = CATALOGS["ssg"]["OS"]
    success = _scene_trials(spec, scoops, objects, budget, randomization, engine, workers)
    per_object = budget.angles * budget.seeds
    chosen = []
    for i in range(len(objects)):
        part = slice(i * per_object, (i + 1) * per_object)
        best = max((name for name in scoops if name != "OS"), key=lambda n: (success[n][part].mean(), n))
        chosen.append(success[best][part])
    best = np.concatenate(chosen)
    value, low, high = interval(best - success["OS"], rng, budget.bootstrap)
    return {"value": value, "low": low, "high": high, "n": int(len(best)), "k": len(catalog),
            "catalog_rate": float(best.mean()), "os_rate": float(success["OS"].mean())}


FLAT_STEP = 0.1
"""How far each design parameter is moved around an optimum, as a share of its range (``design.space``)."""


def flat_directions(hand: str, spec, rows: list[dict], budget: Budget, randomization, engine: str, workers: int
                    ) -> dict:
    """Per design parameter: how much the objective drops when it moves ±10 % of its range around the GA's optima
    (feasible pairs of the study), and what dynamics says there (success at −, optimum, + on the same scenes)."""
    objects = {o.name: o for o in resolve_objects(budget.design_objects)}
    pairs = [row for row in study_pairs(rows, budget) if row["feasible"]]
    names = ("dx", "dy", "length", "width", "gamma_s", "gamma_h")
    result = {}
    probes = []  # (row, name, design) for the dynamic check
    for j, name in enumerate(names):
        drops = []
        for row in pairs:
            evaluator = TopGraspEvaluator(spec, objects[row["object"]], float(row["wall_angle"]))
            x = np.array([row[k] for k in names], dtype=float)
            u = to_unit_cube(x)
            for sign in (-1.0, 1.0):
                v = u.copy()
                v[j] = min(max(v[j] + sign * FLAT_STEP, 0.0), 1.0)
                moved = from_unit_cube(v)
                drops.append(float(row["objective"]) - float(evaluator.evaluate(moved).objective))
                probes.append((row, f"{name}{'+' if sign > 0 else '-'}", scoop_of(moved)))
        result[name] = {"objective_drop_median": float(np.median(drops)) if drops else None,
                        "objective_drop_max": float(np.max(drops)) if drops else None}
    if probes:
        probes += [(row, "optimum", _design_of(row)) for row in pairs]
        success = _pair_trials(spec, probes, budget, randomization, engine, workers).mean(axis=1)
        at = {(p[0]["pair"], p[1]): s for p, s in zip(probes, success, strict=True)}
        optimum = np.array([at[(row["pair"], "optimum")] for row in pairs])
        for name in names:
            moved = np.array([[at[(row["pair"], f"{name}-")], at[(row["pair"], f"{name}+")]] for row in pairs])
            result[name]["success_optimum"] = float(optimum.mean())
            result[name]["success_moved"] = float(moved.mean())
            result[name]["success_change_mean_abs"] = float(np.abs(moved - optimum[:, None]).mean())
    return {"hand": hand, "step": FLAT_STEP, "pairs": len(pairs), "parameters": result}
