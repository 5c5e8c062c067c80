"""DummyVecEnv against SubprocVecEnv, 1 and 2 envs, at each env's real step cost: steps/s, median of repeats.

Each setting builds the env of the ``ppo`` section of the env's hyperparameter file (its kwargs and wrappers),
steps it with random actions for ``steps`` vector steps after a warm-up, and repeats; all settings of one env run
in the same process, one after the other, interleaved by repeat so that a change in machine load hits all of them.

    python -m scoop_gym.agents.rl.vecbench --engine mujoco --out runs/rl/vecbench.json

``--engine`` is the physics engine of ``ScoopGrasp-v0`` (the leaderboard trains on MuJoCo); the tabulated
``ScoopSelect-v0`` (``--dataset``: the collected dataset it replays) and the quasi-static ``ScoopDesign-v0`` step
no physics.
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np

from scoop_gym.atomic import atomic_write_json

from .config import load_hyperparams
from .envs import make_vec_env
from .train import machine

SETTINGS = (("dummy", 1), ("dummy", 2), ("subproc", 1), ("subproc", 2))
STEPS = {"ScoopGrasp-v0": 300, "ScoopSelect-v0": 2000, "ScoopDesign-v0": 400}
"""Vector steps per measure: a few seconds each at the envs' step costs (3.6 ms, 0.1 ms, 8 ms)."""


def _measure(venv, steps: int, rng: np.random.Generator) -> float:
    space = venv.action_space
    n = venv.num_envs
    actions = [np.stack([space.sample() for _ in range(n)]) for _ in range(steps)]
    start = time.perf_counter()
    for a in actions:
        venv.step(a)
    return steps * n / (time.perf_counter() - start)


def bench_env(env_id: str, hand: str = "ssg", repeats: int = 3, steps: int | None = None,
              env_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    hp = load_hyperparams(env_id, "ppo")
    steps = int(steps or STEPS[env_id])
    rng = np.random.default_rng(0)
    venvs = {}
    for kind, n in SETTINGS:
        venv = make_vec_env(env_id, hp, hand, seed=0, n_envs=n, vec_env=kind, extra_kwargs=env_kwargs)
        venv.action_space.seed(0)
        venv.reset()
        _measure(venv, max(10, steps // 10), rng)  # warm-up: caches, first resets
        venvs[(kind, n)] = venv
    rates: dict[tuple, list[float]] = {k: [] for k in venvs}
    try:
        for _ in range(repeats):
            for key, venv in venvs.items():
                rates[key].append(_measure(venv, steps, rng))
    finally:
        for venv in venvs.values():
            venv.close()
    rows = [{"vec_env": k, "n_envs": n, "steps_per_second": statistics.median(v), "repeats": v}
            for (k, n), v in rates.items()]
    best = max(rows, key=lambda r: r["steps_per_second"])
    return {"env_id": env_id, "hand": hand, "vector_steps": steps, "rows": rows,
            "fastest": {"vec_env": best["vec_env"], "n_envs": best["n_envs"]}}


def _env_kwargs(env_id: str, engine: str, dataset: str | None = None) -> dict[str, Any] | None:
    """The env kwargs of ``env_id`` in the bench: ``ScoopGrasp-v0`` on ``engine`` (the only env that steps physics),
    ``ScoopSelect-v0`` replaying ``dataset`` (None: its section's)."""
    if env_id == "ScoopGrasp-v0":
        return {"engine": engine}
    if env_id == "ScoopSelect-v0" and dataset is not None:
        return {"dataset": dataset}
    return None


def table(results: list[dict]) -> str:
    lines = ["| env | DummyVecEnv ×1 | DummyVecEnv ×2 | SubprocVecEnv ×1 | SubprocVecEnv ×2 | fastest |",
             "|---|---|---|---|---|---|"]
    for r in results:
        by = {(row["vec_env"], row["n_envs"]): row["steps_per_second"] for row in r["rows"]}
        cells = " | ".join(f"{by[k]:,.0f}" for k in SETTINGS)
        f = r["fastest"]
        lines.append(f"| {r['env_id']} | {cells} | {f['vec_env']} ×{f['n_envs']} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", default="ScoopGrasp-v0,ScoopSelect-v0,ScoopDesign-v0")
    p.add_argument("--hand", default="ssg")
    p.add_argument("--engine", default="mujoco", help="ScoopGrasp-v0's physics engine (default: mujoco)")
    p.add_argument("--dataset", default=None,
                   help="the dataset ScoopSelect-v0 replays (default: its section's, runs/ssg/data)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default=None, help="JSON file for the figures")
    args = p.parse_args(argv)
    results = [bench_env(e, args.hand, args.repeats, env_kwargs=_env_kwargs(e, args.engine, args.dataset))
               for e in (e.strip() for e in args.envs.split(",")) if e]
    try:
        import os

        load = os.getloadavg()
    except OSError:  # pragma: no cover
        load = None
    doc = {"machine": machine(), "load_average": load, "engine": args.engine, "dataset": args.dataset,
           "results": results}
    print(f"{doc['machine']}; load average {load}")
    print(table(results))
    if args.out:
        atomic_write_json(args.out, doc)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
