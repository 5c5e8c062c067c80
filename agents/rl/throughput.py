"""PPO's training throughput on ``ScoopGrasp-v0`` (``scoop-gym bench --what rl``): env steps per second per core.

Each measure trains PPO with the leaderboard's hyperparameters (the ``ppo`` section of
``hyperparams/ScoopGrasp-v0.yml``: the residual on the scripted controller; and the same with ``env_wrapper: null``,
the from-scratch row) for ``steps`` env steps in this process, on one env (``n_envs: 1``, DummyVecEnv) and one
torch thread: one core's rate, PPO's updates included. The env's construction is not timed (``train`` times
``model.learn`` alone). The median over repeats is reported.

The leaderboard's target is 1,000 env steps/s per core on the SSG with MuJoCo (issue 24).
"""

from __future__ import annotations

import statistics
import tempfile

ENV_ID = "ScoopGrasp-v0"
TARGET_STEPS_PER_S = 1000.0
"""Issue 24's target for PPO training on the SSG with MuJoCo, env steps per second per core."""

VARIANTS = {"residual": {}, "scratch": {"env_wrapper": None}}
"""The control track's two PPO rows: hyperparameter overrides on the ``ppo`` section."""


def bench_ppo(hand: str, engine: str, variant: str = "residual", steps: int = 4096, repeats: int = 3,
              seed: int = 0) -> dict:
    """PPO's training env steps per second on one core for ``hand`` on ``engine`` (median of ``repeats``).

    Raises:
        ValueError: an unknown variant or a non-positive step count.
    """
    import json

    from .train import TRAIN_FILE, train

    if variant not in VARIANTS:
        raise ValueError(f"unknown PPO variant {variant!r}; valid: {', '.join(VARIANTS)}")
    if int(steps) < 1 or int(repeats) < 1:
        raise ValueError(f"steps and repeats must be >= 1, got {steps} and {repeats}")
    overrides = {"n_envs": 1, "vec_env": "dummy", "torch_threads": 1, **VARIANTS[variant]}
    rates, episodes = [], []
    with tempfile.TemporaryDirectory(prefix="scoop-gym-rlbench-") as tmp:
        for r in range(int(repeats)):
            run = train(ENV_ID, "ppo", hand=hand, steps=int(steps), seed=seed + r, out=tmp, overrides=overrides,
                        env_kwargs={"engine": engine}, tag=f"bench{r}", tensorboard=False,
                        command="scoop-gym bench --what rl")
            info = json.loads((run / TRAIN_FILE).read_text(encoding="utf-8"))
            rates.append(info["steps_per_second"])
            episodes.append(info["episodes"])
    return {"env_id": ENV_ID, "algo": "ppo", "variant": variant, "hand": hand, "engine": engine,
            "steps": int(steps), "repeats": int(repeats), "env_steps_per_s_per_core": statistics.median(rates),
            "all_env_steps_per_s": rates, "episodes": episodes}


def run(quick: bool = False, engines=("mujoco",), hands=("ssg", "softhand")) -> dict:
    """Every hand × engine × PPO variant, interleaved by hand so that the engines share the machine's load.

    Returns:
        ``{"ppo": [one :func:`bench_ppo` row each], "target": {...}, "ratios": [MuJoCo over PyBullet per hand and
        variant, when both ran]}``; the target row says whether the SSG's MuJoCo residual rate meets it.
    """
    steps, repeats = (1024, 1) if quick else (8192, 3)
    rows = [bench_ppo(hand, engine, variant, steps, repeats)
            for hand in hands for variant in VARIANTS for engine in engines]
    out: dict = {"quick": bool(quick), "ppo": rows}
    rate = {(r["hand"], r["engine"], r["variant"]): r["env_steps_per_s_per_core"] for r in rows}
    if ("ssg", "mujoco", "residual") in rate:
        value = rate[("ssg", "mujoco", "residual")]
        out["target"] = {"hand": "ssg", "engine": "mujoco", "variant": "residual", "env_steps_per_s_per_core": value,
                         "target": TARGET_STEPS_PER_S, "met": value >= TARGET_STEPS_PER_S}
    if {"mujoco", "pybullet"} <= set(engines):
        out["ratios"] = [{"hand": h, "variant": v,
                          "mujoco_over_pybullet": rate[(h, "mujoco", v)] / rate[(h, "pybullet", v)]}
                         for h in hands for v in VARIANTS]
    return out


def format_report(result: dict) -> str:
    """Human-readable lines of a :func:`run` result."""
    lines = ["(rl) PPO training on ScoopGrasp-v0, one env, one torch thread:"]
    for r in result["ppo"]:
        lines.append(f"    {r['engine']:<8} {r['hand']:<8} {r['variant']:<8} {r['env_steps_per_s_per_core']:7.0f} "
                     f"env steps/s/core ({r['steps']} steps x {r['repeats']})")
    for r in result.get("ratios", []):
        lines.append(f"    mujoco / pybullet, {r['hand']} {r['variant']}: {r['mujoco_over_pybullet']:.2f}x")
    t = result.get("target")
    if t is not None:
        lines.append(f"    target: >= {t['target']:.0f} env steps/s/core (SSG, MuJoCo, residual): "
                     f"{t['env_steps_per_s_per_core']:.0f}, {'met' if t['met'] else 'NOT met'}")
    return "\n".join(lines)
