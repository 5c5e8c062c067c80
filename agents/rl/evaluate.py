"""Evaluate a trained run (or a reference policy) on fresh episodes: success rate with a 95 % Wilson interval.

Every policy goes through SB3's ``evaluate_policy`` on the same kind of env: one monitored env (``DummyVecEnv``,
``n_envs=1``) seeded with ``seed``, so the same seed gives the same episodes for every policy and the same result
twice. Success is ``info[success_key]`` of each episode's last step (``is_success``; ``feasible`` for
``ScoopDesign-v0``).
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

import numpy as np

from scoop_gym.atomic import atomic_write_json
from scoop_gym.stats import wilson_interval

from .config import algo_class, check_hyperparams
from .envs import env_kwargs_for, make_vec_env
from .train import MODEL_FILE, load_config, machine

EVAL_FILE = "eval.json"


def run_episodes(policy, venv, episodes: int, success_key: str, deterministic: bool = True) -> dict[str, Any]:
    """``evaluate_policy`` on ``venv``; per-episode returns, lengths and successes, and their summary."""
    from stable_baselines3.common.evaluation import evaluate_policy

    if int(episodes) < 1:
        raise ValueError(f"episodes must be >= 1, got {episodes}")
    successes: list[bool] = []
    extras: list[dict] = []

    def record(local: dict, _globals: dict) -> None:
        info = local["info"]
        if local["done"] and "episode" in info:
            successes.append(bool(info.get(success_key, False)))
            extras.append({k: info[k] for k in ("object", "scoop", "failure_reason", "rate") if k in info})

    start = time.perf_counter()
    returns, lengths = evaluate_policy(policy, venv, n_eval_episodes=int(episodes), deterministic=deterministic,
                                       return_episode_rewards=True, callback=record, warn=False)
    seconds = time.perf_counter() - start
    n, k = len(successes), int(sum(successes))
    lo_hi = wilson_interval(k, n)
    return {"episodes": n, "successes": k, "success_rate": k / n if n else 0.0,
            "ci95": [max(0.0, lo_hi[0]), min(1.0, lo_hi[1])],
            "mean_return": float(np.mean(returns)), "std_return": float(np.std(returns)),
            "mean_length": float(np.mean(lengths)), "eval_env_steps": int(np.sum(lengths)),
            "eval_seconds": seconds, "per_episode": [{"return": float(r), "length": int(n_), "success": s, **e}
                                                    for r, n_, s, e in zip(returns, lengths, successes, extras,
                                                                           strict=True)]}


def evaluate_run(run: str | os.PathLike, episodes: int = 100, seed: int = 100, env_kwargs: dict | None = None,
                 deterministic: bool = True, out: str | os.PathLike | None = None) -> dict[str, Any]:
    """Load ``run``'s model and evaluate it on ``episodes`` episodes of its env (``env_kwargs`` override the
    training ones, e.g. ``{"dataset": None, "objects": "novel"}`` for live ``ScoopSelect-v0`` trials); writes
    ``RUN/eval.json`` (or ``out``)."""
    run = Path(run)
    config = load_config(run)
    model_path = run / MODEL_FILE
    if not model_path.is_file():
        raise FileNotFoundError(f"{run} has no {MODEL_FILE} (did the training finish?)")
    hp = check_hyperparams(config["hyperparams"], config["algo"], where=f"{run}/config.yml")
    import torch

    torch.set_num_threads(hp["torch_threads"])
    venv = make_vec_env(config["env_id"], hp, config["hand"], seed, n_envs=1, vec_env="dummy",
                        extra_kwargs=env_kwargs)
    try:
        model = algo_class(config["algo"]).load(model_path, device="cpu")
        result = run_episodes(model, venv, episodes, hp["success_key"], deterministic)
    finally:
        venv.close()
    train = {}
    train_path = run / "train.json"
    if train_path.is_file():
        import json

        train = json.loads(train_path.read_text(encoding="utf-8"))
    summary = {"run": str(run), "env_id": config["env_id"], "algo": config["algo"], "hand": config["hand"],
               "tag": config.get("tag"), "policy": f"{config['algo']}" + (f" ({config['tag']})" if config.get("tag")
                                                                          else ""),
               "train_seed": config["seed"], "eval_seed": int(seed), "deterministic": deterministic,
               "env_kwargs": env_kwargs_for(hp, config["hand"], env_kwargs), "success_key": hp["success_key"],
               "train_env_steps": train.get("env_steps"), "train_wall_seconds": train.get("wall_seconds"),
               "machine": machine(), **result}
    atomic_write_json(Path(out) if out is not None else run / EVAL_FILE, summary)
    return summary


def one_line(summary: dict) -> str:
    lo, hi = summary["ci95"]
    return (f"{summary['env_id']} {summary['policy']} ({summary['hand']}): success {summary['success_rate']:.1%} "
            f"[{lo:.1%}, {hi:.1%}] over {summary['episodes']} episodes, mean return {summary['mean_return']:.3f}")


def selection_table(run: str | os.PathLike, model: str | os.PathLike, train: str | os.PathLike,
                    test: str | os.PathLike) -> tuple[Path, str]:
    """Score a ``ScoopSelect-v0`` run's picks on the scenes of dataset ``test`` with the metrics of
    :func:`scoop_gym.agents.selector.evaluate.evaluate_selection`, next to the CNN ``model`` and the baselines;
    writes ``RUN/selection.json`` and ``RUN/selection.md``."""
    import torch
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.evaluate import evaluate_selection, report
    from scoop_gym.agents.selector.train import load_checkpoint

    run = Path(run)
    config = load_config(run)
    if config["env_id"] != "ScoopSelect-v0":
        raise ValueError(f"--selection-test is for ScoopSelect-v0 runs, {run} is a {config['env_id']} run")
    agent = algo_class(config["algo"]).load(run / MODEL_FILE, device="cpu")
    cnn, _ = load_checkpoint(model)
    train_data, test_data = load_dataset(train), load_dataset(test)

    def pick(X: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return np.concatenate([agent.predict(X[i:i + 64], deterministic=True)[0]
                                   for i in range(0, len(X), 64)])

    name = f"PPO ({run.name})" if config["algo"] == "ppo" else f"{config['algo'].upper()} ({run.name})"
    result = evaluate_selection(cnn, train_data, test_data, pickers={name: pick})
    result.update(run=str(run), model=str(model), train=str(train), test=str(test))
    atomic_write_json(run / "selection.json", result)
    text = report(result)
    (run / "selection.md").write_text(text, encoding="utf-8")
    return run / "selection.json", text
