"""Evaluation of the episode tracks (``control``, ``select``): a policy on each split's fixed episodes.

Every policy of a track meets the same episodes: one env per split, built with the split's kwargs on top of the
hand's, on the unit's engine, seeded with the protocol's ``eval_seed``, and run through SB3's
``evaluate_policy`` (deterministic actions) by :func:`scoop_gym.agents.rl.evaluate.run_episodes`. A seed's score
on a split is its success rate over those episodes (``values``: one 0/1 per episode, in episode order).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

SUCCESS_KEY = "is_success"


def split_kwargs(spec: dict, split: str, engine: str) -> dict:
    """Env kwargs of ``split`` for the unit ``spec`` on ``engine`` (hand's kwargs, then the split's)."""
    return {**spec["hand_env_kwargs"], **spec["eval"]["splits"][split], "engine": engine}


def compact(result: dict) -> dict:
    """What a record keeps of :func:`run_episodes`' result: per-episode success (0/1) and object, in order."""
    per = result["per_episode"]
    return {"episodes": result["episodes"], "values": [1.0 if e["success"] else 0.0 for e in per],
            "objects": [e.get("object") for e in per], "mean_return": result["mean_return"],
            "eval_env_steps": result["eval_env_steps"], "seconds": result["eval_seconds"]}


def evaluate_reference(spec: dict, engine: str, paths: dict[str, str]) -> dict[str, dict]:
    """The reference policy of ``spec`` on every split; ``{split: compact result}``."""
    import torch
    from scoop_gym.agents.rl.envs import make_vec_env
    from scoop_gym.agents.rl.evaluate import run_episodes

    from .policies import make_policy

    torch.set_num_threads(1)
    hp = {"env_kwargs": {}, "env_wrapper": [], "success_key": SUCCESS_KEY, "n_envs": 1, "vec_env": "dummy"}
    out = {}
    for split in spec["eval"]["splits"]:
        venv = make_vec_env(spec["env_id"], hp, spec["hand"], spec["eval"]["seed"], n_envs=1, vec_env="dummy",
                            extra_kwargs=split_kwargs(spec, split, engine))
        try:
            policy = make_policy(spec["row"]["policy"], venv, spec["seed"], paths)
            out[split] = compact(run_episodes(policy, venv, spec["eval"]["episodes"], SUCCESS_KEY))
        finally:
            venv.close()
    return out


def evaluate_model(run: str | os.PathLike, spec: dict, engine: str, folder: str | os.PathLike) -> dict[str, dict]:
    """A trained run folder on every split of ``spec`` (``eval-<split>-<engine>.json`` in ``folder``)."""
    from scoop_gym.agents.rl.evaluate import evaluate_run

    out = {}
    for split in spec["eval"]["splits"]:
        start = time.perf_counter()
        summary = evaluate_run(run, spec["eval"]["episodes"], spec["eval"]["seed"],
                               split_kwargs(spec, split, engine), out=Path(folder) / f"eval-{split}-{engine}.json")
        out[split] = compact(summary)
        out[split]["seconds"] = time.perf_counter() - start
    return out
