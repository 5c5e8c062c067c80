"""Reference policies, evaluated exactly as trained runs are (:func:`scoop_gym.agents.rl.evaluate.run_episodes`).

* ``scripted`` — ``ScoopGrasp-v0``: the hybrid force–velocity controller
  (:class:`scoop_gym.control.scripted.ScoopGraspController`);
* ``random`` — any env: uniform actions from a seeded action space;
* ``cnn`` — ``ScoopSelect-v0``: the supervised VoxNet selector's top pick (``--model selector.pt``);
* ``best-average`` — ``ScoopSelect-v0``: always the scoop with the best mean rate in a training dataset
  (``--train DATA``);
* ``ga``, ``cmaes`` — ``ScoopDesign-v0``: the per-pair optimizers of the design agent
  (:func:`scoop_gym.agents.design.runner.design_pair`) run on each episode's object–wall pair; their best design
  is the action.

Each is a policy object with SB3's ``predict(observation, state, episode_start, deterministic)``.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from scoop_gym.atomic import atomic_write_json

from .config import load_hyperparams
from .envs import env_kwargs_for, make_vec_env
from .evaluate import run_episodes
from .train import machine

BASELINES = ("scripted", "random", "cnn", "best-average", "ga", "cmaes")
_ENV_OF = {"scripted": ("ScoopGrasp-v0",), "cnn": ("ScoopSelect-v0",), "best-average": ("ScoopSelect-v0",),
           "ga": ("ScoopDesign-v0",), "cmaes": ("ScoopDesign-v0",)}


class _Policy:
    def __init__(self, venv):
        self.venv = venv

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        return np.stack([self.act(i, observation[i]) for i in range(len(observation))]), state


class ScriptedPolicy(_Policy):
    """The scripted controller, one per sub-env (it resets itself at time 0 of an episode)."""

    def __init__(self, venv):
        from scoop_gym.control.scripted import ScoopGraspController

        super().__init__(venv)
        dt = venv.get_attr("control_dt")
        self.controllers = [ScoopGraspController(d) for d in dt]

    def act(self, i, obs):
        return np.asarray(self.controllers[i](obs), dtype=np.float32)


class RandomPolicy(_Policy):
    def __init__(self, venv, seed: int):
        super().__init__(venv)
        self.space = venv.action_space
        self.space.seed(seed)

    def act(self, i, obs):
        return self.space.sample()


class SelectorPolicy(_Policy):
    """The supervised CNN's top pick."""

    def __init__(self, venv, model_path: str | os.PathLike, scoops: list[str]):
        from scoop_gym.agents.selector.train import load_checkpoint

        super().__init__(venv)
        self.model, meta = load_checkpoint(model_path)
        names = meta.get("scoops") or meta.get("scoop_names")
        if names is not None and list(names) != list(scoops):
            raise ValueError(f"selector {model_path} scores scoops {list(names)}, the env offers {scoops}")

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        from scoop_gym.agents.selector.predict import predict

        return predict(self.model, np.asarray(observation)).argmax(axis=1), state


class FixedPolicy(_Policy):
    def __init__(self, venv, action: int):
        super().__init__(venv)
        self.action = int(action)

    def act(self, i, obs):
        return self.action


class OptimizerPolicy(_Policy):
    """Run the design agent's optimizer on the env's current pair; its best design (in [-1, 1]) is the action."""

    def __init__(self, venv, optimizer: str, hand: str, seed: int):
        from scoop_gym.agents.design.runner import DesignSettings

        super().__init__(venv)
        self.settings = DesignSettings(hand=hand, optimizer=optimizer, seed=seed)
        self.settings.check()
        self.count = 0
        self.seconds: list[float] = []

    def act(self, i, obs):
        from scoop_gym.agents.design.runner import DesignPair, design_pair

        env = self.venv.envs[i].unwrapped
        obj, angle = env._pair
        row = design_pair(self.settings, DesignPair(self.count, obj.name, obj, angle))
        self.count += 1
        self.seconds.append(row["seconds"])
        from scoop_gym.design.space import to_unit_cube

        x = np.array([row[k] for k in ("dx", "dy", "length", "width", "gamma_s", "gamma_h")])
        return (2.0 * to_unit_cube(x) - 1.0).astype(np.float32)


def best_average_scoop(train: str | os.PathLike) -> tuple[int, str]:
    from scoop_gym.agents.selector.data import load_dataset

    data = load_dataset(train)
    keep = ~data.augmented
    j = int(data.Y[keep].mean(axis=0).argmax())
    return j, data.scoops[j]


def evaluate_baseline(name: str, env_id: str, hand: str = "ssg", episodes: int = 100, seed: int = 100,
                      env_kwargs: dict[str, Any] | None = None, model: str | None = None, train: str | None = None,
                      out: str | os.PathLike | None = None) -> dict[str, Any]:
    """Evaluate reference policy ``name`` on ``env_id`` (env kwargs: the ``ppo`` section's, then ``env_kwargs``)."""
    if name not in BASELINES:
        raise ValueError(f"unknown baseline {name!r}; valid: {', '.join(BASELINES)}")
    if name in _ENV_OF and env_id not in _ENV_OF[name]:
        raise ValueError(f"baseline {name!r} is for {', '.join(_ENV_OF[name])}, not {env_id}")
    hp = load_hyperparams(env_id, "ppo", overrides={"env_wrapper": None})
    import torch

    torch.set_num_threads(hp["torch_threads"])
    venv = make_vec_env(env_id, hp, hand, seed, n_envs=1, vec_env="dummy", extra_kwargs=env_kwargs)
    extra: dict[str, Any] = {}
    try:
        if name == "scripted":
            policy = ScriptedPolicy(venv)
        elif name == "random":
            policy = RandomPolicy(venv, seed)
        elif name == "cnn":
            if model is None:
                raise ValueError("baseline cnn needs --model (a selector checkpoint from scoop-gym train-selector)")
            policy = SelectorPolicy(venv, model, venv.get_attr("scoop_names")[0])
            extra["model"] = str(model)
        elif name == "best-average":
            if train is None:
                raise ValueError("baseline best-average needs --train (the selector's training dataset)")
            j, scoop = best_average_scoop(train)
            policy = FixedPolicy(venv, j)
            extra.update(train=str(train), scoop=scoop)
        else:
            policy = OptimizerPolicy(venv, name, hand, seed)
        result = run_episodes(policy, venv, episodes, hp["success_key"])
        if isinstance(policy, OptimizerPolicy):
            extra["optimizer_seconds_per_pair"] = float(np.mean(policy.seconds))
    finally:
        venv.close()
    summary = {"env_id": env_id, "policy": name, "algo": None, "hand": hand, "eval_seed": int(seed),
               "env_kwargs": env_kwargs_for(hp, hand, env_kwargs), "success_key": hp["success_key"],
               "train_env_steps": 0, "train_wall_seconds": 0.0, "machine": machine(), **extra, **result}
    if out is not None:
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(out, summary)
    return summary
