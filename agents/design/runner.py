"""The design run: one optimization per object–wall pair, in a process pool, resumable.

``run_design`` draws the pairs (each object of a set × ``orientations`` random wall
orientations γc ∈ [0, 2π) in the object's frame, SPEC §2), optimizes each pair's design and
appends one JSON row per pair to ``OUT/designs.jsonl`` as it finishes (written whole,
flushed and fsynced). Re-running the same command skips the pairs already in the file, so a
killed run resumes with no pair lost or repeated; ``OUT/run.json`` records the settings and a
resume with different settings is refused. Pair ``i`` is optimized with its own generator
``SeedSequence([seed, i])``, so rows do not depend on the number of workers or the order in
which pairs finish.
"""

from __future__ import annotations

import hashlib
import math
import os
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scoop_gym.agents.design import optimizers
from scoop_gym.agents.design.objectives import OBJECTIVES, QuasiStaticObjective, RolloutObjective
from scoop_gym.agents.design.rerank import CandidateRecorder, rerank, trial_seed

from scoop_gym.design.space import SPACE_DIM, from_unit_cube
from scoop_gym.grasp.quality import DEFAULT_QUALITY, QUALITY_METRICS
from scoop_gym.grasp.topgrasp import NOMINAL_GAP, TopGraspEvaluator
from scoop_gym.jsonl import appender, pin_settings, read_jsonl
from scoop_gym.objects import ObjectSpec
from scoop_gym.parallel import check_backend, run_tasks
from scoop_gym.provenance import LEGACY_STAMP, result_stamp
from scoop_gym.sim import check_engine

OPTIMIZERS = ("ga", "random", "cmaes")
RERANK_OFF = {"rerank": 0, "rerank_trials": 3, "rerank_engine": "mujoco"}
"""The re-ranking settings of a run folder written before they existed (none)."""
ROLLOUT_SEED_SCHEME = 2
"""How the rollout objective seeds its trials: scheme 1 gave every pair the run's seed, scheme 2 each pair its own
(:func:`~scoop_gym.agents.design.rerank.trial_seed`, as the re-ranking and the leaderboard do)."""
ROLLOUT_LEGACY = {"rollout_engine": "pybullet", "rollout_seed_scheme": 1}
"""The rollout settings of a rollout-objective run folder written before they were stored."""
DESIGNS_FILE = "designs.jsonl"
SETTINGS_FILE = "run.json"


@dataclass(frozen=True)
class DesignPair:
    """One object–wall pair: the object in its resting frame and the wall direction γc (rad) in it."""

    index: int
    name: str
    obj: ObjectSpec
    wall_angle: float


SEED_SCHEME = 2
"""How per-object draws are seeded (:func:`name_entropy`); stored with design runs, datasets and pose caches.

Scheme 1 kept only a name's first 8 bytes, so ``pringles_standing`` and ``pringles_lying`` (or
``large_marker`` and ``large_marble``) drew the same wall angles, scenes and pose candidates. Stores without
the field are scheme 1's and are refused rather than resumed with other draws.
"""


def name_entropy(name: str) -> int:
    """A stable 128-bit integer hashed from an object's whole name, to seed its draws apart from the others'."""
    return int.from_bytes(hashlib.sha256(name.encode("utf-8")).digest()[:16], "little")


def make_pairs(objects: Sequence[ObjectSpec], orientations: int = 6, seed: int = 0) -> list[DesignPair]:
    """Each object × ``orientations`` wall angles drawn uniformly in [0, 2π) (seeded by ``seed``).

    Pair names are ``"<object>#<k>"``; angles depend only on the seed and the object's name.
    """
    if orientations < 1:
        raise ValueError(f"orientations must be >= 1, got {orientations}")
    pairs = []
    for obj in objects:
        rng = np.random.default_rng(np.random.SeedSequence([seed, name_entropy(obj.name)]))
        for k, angle in enumerate(rng.uniform(0.0, 2 * math.pi, orientations)):
            pairs.append(DesignPair(len(pairs), f"{obj.name}#{k}", obj, float(angle)))
    return pairs


@dataclass(frozen=True)
class DesignSettings:
    """Everything a row depends on besides its pair (stored in ``run.json``)."""

    hand: str
    optimizer: str = "ga"
    objective: str = "gii"
    quality: str = DEFAULT_QUALITY
    seed: int = 0
    orientations: int = 6
    budget: int = 1600  # objective evaluations for random search and CMA-ES (about the GA's median)
    budget_match: str | None = None  # a GA run folder: give each pair the evaluations the GA spent on it
    population: int = 100
    # Stall-based stopping: the best objective gained < tolerance over stall_generations
    # generations. 3 / 1e-3 stops after ~10 generations (the source: 6.7) at ~1.3 s per pair on
    # the SSG; 5 / 1e-4 runs ~18 generations and 1.8x the time for +0.013 median objective (docs/design.md).
    stall_generations: int = 3
    tolerance: float = 1e-3
    rollout_trials: int = 3
    rollout_engine: str = "mujoco"  # the engine of the rollout objective's trials
    gap: float = NOMINAL_GAP
    # Re-rank the optimizer's best distinct feasible candidates by scripted trials (agents/design/rerank.py):
    # how many (0: no re-ranking), trials each, and the engine that runs them.
    rerank: int = 0
    rerank_trials: int = 3
    rerank_engine: str = "mujoco"

    def check(self) -> None:
        if self.optimizer not in OPTIMIZERS:
            raise ValueError(f"unknown optimizer {self.optimizer!r}; valid: {', '.join(OPTIMIZERS)}")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"unknown objective {self.objective!r}; valid: {', '.join(OBJECTIVES)}")
        if self.quality not in QUALITY_METRICS:
            raise ValueError(f"unknown quality {self.quality!r}; valid: {', '.join(QUALITY_METRICS)}")
        if self.budget_match is not None and self.optimizer == "ga":
            raise ValueError("budget_match is for the random and cmaes optimizers (it matches a GA run)")
        if not (self.tolerance >= 0):
            raise ValueError(f"tolerance must be >= 0, got {self.tolerance}")
        for name in ("budget", "population", "rollout_trials", "orientations", "stall_generations", "rerank_trials"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.rerank < 0:
            raise ValueError(f"rerank must be >= 0 candidates, got {self.rerank}")
        if self.rerank and self.objective != "gii":
            raise ValueError("rerank re-ranks the quasi-static objective's candidates: use it with objective 'gii'")
        check_engine(self.rerank_engine)
        check_engine(self.rollout_engine)


def design_pair(settings: DesignSettings, pair: DesignPair, budget: int | None = None,
                rerank_seed: int | None = None) -> dict:
    """Optimize one pair; the JSON row (SI units) that goes into ``designs.jsonl``.

    ``budget`` overrides ``settings.budget`` for random search and CMA-ES (matched budgets). With
    ``settings.rerank``, the optimizer's best distinct feasible candidates are re-ranked by scripted trials
    (:mod:`~scoop_gym.agents.design.rerank`), seeded ``rerank_seed`` (default
    :func:`~scoop_gym.agents.design.rerank.trial_seed` of the run's seed and the pair); ``seconds`` includes
    them, and the row records their count (``rerank_trials_run``) and each candidate's rate.
    """
    budget = settings.budget if budget is None else int(budget)
    start = time.perf_counter()
    rng = np.random.default_rng(np.random.SeedSequence([settings.seed, pair.index]))
    if settings.objective == "gii":
        objective: Callable = QuasiStaticObjective(settings.hand, pair.obj, pair.wall_angle, settings.gap,
                                                   settings.quality)
    else:  # each pair's own trial seeds, the same for all its candidates (common random numbers)
        objective = RolloutObjective(settings.hand, pair.obj, pair.wall_angle, settings.rollout_trials,
                                     seed=trial_seed(settings.seed, pair.index), engine=settings.rollout_engine)
    recorder = CandidateRecorder(objective) if settings.rerank else None
    scored = objective if recorder is None else recorder
    if settings.optimizer == "ga":
        result = optimizers.genetic_algorithm(scored, SPACE_DIM, rng, population=settings.population,
                                              stall_generations=settings.stall_generations,
                                              tolerance=settings.tolerance)
    elif settings.optimizer == "random":
        result = optimizers.random_search(scored, SPACE_DIM, rng, budget=budget, batch=settings.population)
    else:
        result = optimizers.cma_es(scored, SPACE_DIM, rng, budget=budget)
    u, score, feasible, reranked = result.x, float(result.score), bool(result.feasible), {}
    candidates = recorder.best(settings.rerank) if recorder is not None else []
    if candidates:  # none feasible: the optimizer's own winner stands
        seed = trial_seed(settings.seed, pair.index) if rerank_seed is None else int(rerank_seed)
        best, rates = rerank(settings.hand, pair.obj, pair.wall_angle, [c for c, _ in candidates],
                             settings.rerank_trials, seed, settings.rerank_engine)
        u, score, feasible = candidates[best][0], candidates[best][1], True
        reranked = {"rerank_trials_run": len(candidates) * settings.rerank_trials, "rerank_rates": rates,
                    "rerank_pick": best}
    seconds = time.perf_counter() - start
    x = from_unit_cube(u)
    # The quasi-static verdict (GII) of the winner, whatever objective chose it (for the fidelity study).
    evaluator = objective.evaluator if isinstance(objective, QuasiStaticObjective) else \
        TopGraspEvaluator(settings.hand, pair.obj, pair.wall_angle, settings.gap)
    verdict = evaluator.evaluate(x)
    gii = verdict.quality if evaluator.quality_name == "gii" else evaluator.quality_of(verdict, "gii")
    dx, dy, length, width, gamma_s, gamma_h = (float(v) for v in x)
    return {
        "pair": pair.name, "index": pair.index, "object": pair.obj.name, "wall_angle": pair.wall_angle,
        "hand": settings.hand, "dx": dx, "dy": dy, "length": length, "width": width, "gamma_s": gamma_s,
        "gamma_h": gamma_h, "objective": score, "gii": gii, "alignment": verdict.alignment,
        "feasible": feasible, "reason": verdict.reason, "generations": int(result.generations),
        "evaluations": int(result.evaluations), "seconds": seconds, "seed": settings.seed,
        "optimizer": settings.optimizer, "objective_kind": settings.objective, "quality": settings.quality,
        **reranked,
    }


def _pinned(settings: DesignSettings) -> dict:
    """The settings ``run.json`` pins: all of them with the provenance stamp, less the rollout objective's engine
    where the run does not use that objective (a quasi-static run's rows do not depend on it)."""
    pinned = {**asdict(settings), **result_stamp(), "seed_scheme": SEED_SCHEME}
    if settings.objective == "rollout":
        pinned["rollout_seed_scheme"] = ROLLOUT_SEED_SCHEME
    else:
        del pinned["rollout_engine"]
    return pinned


def _design_task(args: tuple[DesignSettings, DesignPair, int | None]) -> dict:
    return design_pair(*args)


def read_designs(path: str | os.PathLike) -> list[dict]:
    """Rows of a ``designs.jsonl`` (a line torn by a kill is skipped); one row per pair, first wins."""
    return read_jsonl(path, "pair")


def run_design(settings: DesignSettings, objects: Sequence[ObjectSpec], out: str | os.PathLike,
               workers: int = 1, progress: bool = False, limit: int | None = None, backend: str = "process",
               address: str | None = None) -> list[dict]:
    """Design every pair of ``objects`` × ``settings.orientations``; rows in pair order.

    Args:
        settings: hand, optimizer, objective, seed, ...
        objects: the objects (e.g. ``resolve_objects("design")``).
        out: the run folder (created); ``designs.jsonl`` and ``run.json`` go there.
        workers: processes.
        progress: show a progress bar.
        limit: design only the first ``limit`` pairs (a partial run that a later call completes).
        backend: ``"process"`` (a local process pool) or ``"ray"`` (Ray tasks; rows are the same).
        address: with ``backend="ray"``, the cluster to join (``"auto"``, ``"ray://host:10001"``);
            None starts a local Ray instance with ``workers`` CPUs.
    """
    settings.check()
    check_backend(backend)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pin_settings(out / SETTINGS_FILE, _pinned(settings), "a design run",
                 legacy={**LEGACY_STAMP, "seed_scheme": 1, **RERANK_OFF, **ROLLOUT_LEGACY})
    pairs = make_pairs(objects, settings.orientations, settings.seed)
    if limit is not None:
        pairs = pairs[:limit]
    log = out / DESIGNS_FILE
    done = {row["pair"] for row in read_designs(log)}
    todo = [p for p in pairs if p.name not in done]
    budgets: dict[str, int] = {}
    if settings.budget_match is not None:
        budgets = {row["pair"]: int(row["evaluations"])
                   for row in read_designs(Path(settings.budget_match) / DESIGNS_FILE)}
        missing = [p.name for p in todo if p.name not in budgets]
        if missing:
            raise ValueError(f"{settings.budget_match} has no GA row for {len(missing)} pair(s), e.g. {missing[0]}")
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(pairs), initial=len(pairs) - len(todo), desc=f"{settings.hand} design", unit="pair")
    try:
        with appender(log, after=lambda row: bar.update() if bar else None) as append:
            tasks = [(settings, p, budgets.get(p.name)) for p in todo]
            for _, row in run_tasks(_design_task, tasks, workers, backend, address):
                append(row)
    finally:
        if bar:
            bar.close()
    by_pair = {row["pair"]: row for row in read_designs(log)}
    return [by_pair[p.name] for p in pairs if p.name in by_pair]
