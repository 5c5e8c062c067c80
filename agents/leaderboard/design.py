"""The ``design`` track: each method designs a scoop for every held-out object–wall pair, and the design's
**dynamic** success is measured there.

Pairs come from :func:`scoop_gym.agents.design.runner.make_pairs` (each object of the ``pairs`` set × its
``orientations`` wall angles, seeded with the protocol's ``eval_seed``), the same for every method. A design's
score on a pair is the success rate of ``trials`` scripted ``ScoopGrasp-v0`` trials on the unit's engine
(:func:`scoop_gym.trials.pair_success_rate`, seeds ``eval_seed · 100000 + 1000 · pair + k``: the same trials for
every method); a seed's score is the mean over the pairs. Cost per pair: the objective evaluations and seconds
the method spent to design it (0 evaluations for a fixed scoop and for the amortized designer's forward pass).

Methods: ``original`` (the hand's own scoop: OS, or none), ``best-catalog`` (the catalog scoop with the best
dynamic success on the ``catalog_pairs``, then used everywhere; its selection trials are recorded),
``ga`` / ``cmaes`` / ``random`` (:func:`~scoop_gym.agents.design.runner.design_pair` on the quasi-static
objective; ``random`` at the GA's per-pair evaluations with ``budget_match``), ``rollout-search`` (random search
on the success rate of a few scripted trials of each candidate, on the unit's engine), ``ga-rerank`` (the GA, then
its best distinct feasible candidates re-ranked by a few trials each on the unit's engine), and a trained designer
(a ``ScoopDesign-v0`` policy: one forward pass per pair).

The trials a method runs while designing are seeded ``TRIAL_SEED_BASE · (seed + 1) + 1000 · pair + k``
(:func:`scoop_gym.agents.design.rerank.trial_seed`), apart from
the evaluation's (``eval_seed · 100000 + ...``, 10,000,000 and up at the protocol's seed 100; the manifest's seeds
0–4 stay below it), so no method sees the trials it is scored on; they count in its cost as ``trials`` per pair.
"""

from __future__ import annotations

import os
import time

import numpy as np

DESIGN_KEYS = ("dx", "dy", "length", "width", "gamma_s", "gamma_h")


def make_pairs(cfg: dict, seed: int):
    """The pairs of a ``pairs`` block (``objects``, ``orientations``), seeded ``seed``."""
    from scoop_gym.agents.design.runner import make_pairs as pairs_of

    from scoop_gym.objects import resolve_objects

    return pairs_of(resolve_objects(cfg["objects"]), int(cfg["orientations"]), seed=seed)


def to_scoop(hand: str, design: dict):
    """A design record (``{"scoop": name}`` or ``{"x": [dx, dy, l, w, γs, γh]}``, SI) -> ``ScoopDesign`` or None."""
    if "scoop" in design:
        from scoop_gym.design import resolve_scoop

        return resolve_scoop(hand, design["scoop"])
    from scoop_gym.design.space import scoop_of

    return scoop_of(np.asarray(design["x"], dtype=float))


def dynamic_success(hand: str, designs: list[dict], pairs, trials: int, eval_seed: int, engine: str) -> list[float]:
    """Each pair's dynamic success rate of its design.

    Args:
        hand: ``"ssg"`` or ``"softhand"``.
        designs: one design record per pair (see :func:`to_scoop`), in pair order.
        pairs: :class:`~scoop_gym.agents.design.runner.DesignPair` s.
        trials: scripted trials per pair.
        eval_seed: the protocol's evaluation seed (pair ``i``'s trials are seeded
            ``eval_seed · 100000 + 1000 · i + k``).
        engine: the physics engine of the trials.

    Returns:
        The success rate in [0, 1] of each pair's trials.
    """
    from scoop_gym.trials import pair_success_rate

    return [pair_success_rate(hand, to_scoop(hand, d), p.obj, p.wall_angle, int(trials),
                              seed=eval_seed * 100000 + 1000 * p.index, engine=engine)
            for d, p in zip(designs, pairs, strict=True)]


def _optimize(hand: str, optimizer: str, settings: dict, seed: int, pairs, budgets=None) -> list[dict]:
    """The optimizer on the quasi-static objective (``budgets``: each pair's evaluations, for random search and
    CMA-ES at the GA's)."""
    from scoop_gym.agents.design.runner import DesignSettings

    s = DesignSettings(hand=hand, optimizer=optimizer, seed=seed, **settings)
    return _design_each(s, pairs, lambda row: 0, budgets=budgets)


def _search_seed(seed: int, pair) -> int:
    from scoop_gym.agents.design.rerank import trial_seed

    return trial_seed(seed, pair.index)


def _rollout_search(hand: str, settings: dict, seed: int, pairs, engine: str) -> list[dict]:
    """Random search on the success rate of ``trials`` scripted trials per candidate on ``engine`` (``scoop-gym
    design --method rollout-search``: :func:`~scoop_gym.agents.design.runner.design_pair`, each pair's candidates
    on the same design-time trial seeds)."""
    from scoop_gym.agents.design.runner import DesignSettings

    s = DesignSettings(hand=hand, optimizer="random", objective="rollout", seed=int(seed),
                       budget=int(settings["budget"]), population=int(settings.get("population", settings["budget"])),
                       rollout_trials=int(settings["trials"]), rollout_engine=engine)
    return _design_each(s, pairs, lambda row: int(row["evaluations"]) * s.rollout_trials)


def _ga_rerank(hand: str, settings: dict, seed: int, pairs, engine: str) -> list[dict]:
    """The GA on the quasi-static objective, then its ``candidates`` best distinct feasible points re-ranked by
    ``trials`` scripted trials each on ``engine`` (``scoop-gym design --method ga-rerank``:
    :func:`~scoop_gym.agents.design.runner.design_pair`, with the design-time trial seeds); the GA's own winner
    where none is feasible."""
    from scoop_gym.agents.design.runner import DesignSettings

    from scoop_gym.grasp.quality import DEFAULT_QUALITY

    s = DesignSettings(hand=hand, optimizer="ga", seed=int(seed), quality=settings.get("quality", DEFAULT_QUALITY),
                       population=int(settings["population"]), stall_generations=int(settings["stall_generations"]),
                       tolerance=float(settings["tolerance"]), rerank=int(settings["candidates"]),
                       rerank_trials=int(settings["trials"]), rerank_engine=engine)
    return _design_each(s, pairs, lambda row: int(row.get("rerank_trials_run", 0)),
                        rerank_seed=lambda pair: _search_seed(int(seed), pair))


def _design_each(settings, pairs, trials_of, budgets=None, rerank_seed=None) -> list[dict]:
    """:func:`~scoop_gym.agents.design.runner.design_pair` on each pair (``budgets[i]``: pair ``i``'s
    evaluations; ``rerank_seed(pair)``: its re-ranking trials' first seed); one design record per pair (SI), with
    the trials ``trials_of(row)`` the design ran while designing."""
    from scoop_gym.agents.design.runner import design_pair

    settings.check()
    out = []
    for i, pair in enumerate(pairs):
        row = design_pair(settings, pair, None if budgets is None else int(budgets[i]),
                          rerank_seed=None if rerank_seed is None else rerank_seed(pair))
        out.append({"x": [float(row[k]) for k in DESIGN_KEYS], "evaluations": int(row["evaluations"]),
                    "trials": int(trials_of(row)), "seconds": float(row["seconds"]),
                    "feasible": bool(row["feasible"])})
    return out


def best_catalog(hand: str, catalog: list[str], cfg: dict, engine: str, eval_seed: int) -> dict:
    """The catalog scoop with the best mean dynamic success on the ``catalog_pairs`` (first on ties)."""
    start = time.perf_counter()
    pairs = make_pairs(cfg, int(cfg.get("seed", 0)))
    rates = {name: float(np.mean(dynamic_success(hand, [{"scoop": name}] * len(pairs), pairs, cfg["trials"],
                                                 eval_seed, engine))) for name in catalog}
    best = max(catalog, key=lambda n: (rates[n], -catalog.index(n)))
    return {"scoop": best, "rates": rates, "trials": len(pairs) * len(catalog) * int(cfg["trials"]),
            "seconds": time.perf_counter() - start}


def reference_designs(spec: dict, budget_record: dict | None = None) -> tuple[list[dict], dict]:
    """The designs of a reference method on the held-out pairs, and what its record adds (its choice)."""
    hand, row, ev = spec["hand"], spec["row"], spec["eval"]
    pairs = make_pairs(ev["pairs"], ev["seed"])
    policy = row["policy"]
    if policy == "original":
        name = spec["hand_scoops"]["original"]
        return [{"scoop": name, "evaluations": 0, "seconds": 0.0} for _ in pairs], {"scoop": name}
    if policy == "best-catalog":
        choice = best_catalog(hand, list(spec["hand_scoops"]["catalog"]), ev["catalog_pairs"], spec["engine"],
                              ev["seed"])
        per_pair = choice["seconds"] / len(pairs)
        return [{"scoop": choice["scoop"], "evaluations": 0, "seconds": per_pair} for _ in pairs], {"choice": choice}
    if policy == "rollout-search":
        return _rollout_search(hand, dict(row["settings"]), spec["seed"], pairs, spec["engine"]), {}
    if policy == "ga-rerank":
        return _ga_rerank(hand, dict(row["settings"]), spec["seed"], pairs, spec["engine"]), {}
    budgets = None
    if row.get("budget_match") is not None:
        if budget_record is None:
            raise ValueError(f"row {row['id']}: budget_match needs the {row['budget_match']} row's record")
        budgets = [d["evaluations"] for d in budget_record["designs"]]
    return _optimize(hand, policy, dict(row.get("settings") or {}), spec["seed"], pairs, budgets), {}


def model_designs(run: str | os.PathLike, spec: dict) -> list[dict]:
    """A trained ``ScoopDesign-v0`` run's design for each held-out pair: one deterministic forward pass each."""
    from pathlib import Path

    from scoop_gym.agents.rl.config import algo_class, check_hyperparams
    from scoop_gym.agents.rl.envs import env_kwargs_for, make_env
    from scoop_gym.agents.rl.train import MODEL_FILE, load_config

    from scoop_gym.design.space import from_unit_cube

    config = load_config(run)
    hp = check_hyperparams(config["hyperparams"], config["algo"], where=f"{run}/config.yml")
    model = algo_class(config["algo"]).load(Path(run) / MODEL_FILE, device="cpu")
    env = make_env(spec["env_id"], env_kwargs_for(hp, config["hand"]), hp["env_wrapper"], hp["success_key"])
    out = []
    try:
        for pair in make_pairs(spec["eval"]["pairs"], spec["eval"]["seed"]):
            start = time.perf_counter()
            obs, _ = env.reset(options={"object": pair.obj, "wall_angle": pair.wall_angle})
            action, _ = model.predict(obs, deterministic=True)
            x = from_unit_cube((np.clip(np.asarray(action, dtype=float), -1.0, 1.0) + 1.0) / 2.0)
            out.append({"x": [float(v) for v in x], "evaluations": 0, "seconds": time.perf_counter() - start})
    finally:
        env.close()
    return out


def score(spec: dict, designs: list[dict], engine: str) -> dict[str, dict]:
    """``{"heldout": ...}``: each pair's dynamic success of its design on ``engine``, as the episode tracks'
    splits are stored (``values`` per pair, in pair order)."""
    ev = spec["eval"]
    pairs = make_pairs(ev["pairs"], ev["seed"])
    start = time.perf_counter()
    values = dynamic_success(spec["hand"], designs, pairs, ev["pairs"]["trials"], ev["seed"], engine)
    return {"heldout": {"episodes": len(pairs), "values": values, "objects": [p.obj.name for p in pairs],
                        "trials_per_pair": int(ev["pairs"]["trials"]), "seconds": time.perf_counter() - start,
                        "evaluations_per_pair": float(np.mean([d["evaluations"] for d in designs])),
                        "design_trials_per_pair": float(np.mean([d.get("trials", 0) for d in designs])),
                        "design_seconds_per_pair": float(np.mean([d["seconds"] for d in designs]))}}
