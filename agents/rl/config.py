"""Hyperparameter files: one YAML per env id in ``hyperparams/``, one section per algorithm (rl-baselines3-zoo style).

A section holds the training settings read here and the algorithm's own constructor arguments, passed through::

    ppo:
      n_timesteps: 20000          # environment steps
      policy: MlpPolicy
      n_envs: 1                   # parallel envs during training
      vec_env: dummy              # dummy | subproc
      env_kwargs: {object: training}
      env_wrapper:                # a list of {dotted.path: kwargs}, applied in order (zoo's env_wrapper)
        - scoop_gym.agents.rl.wrappers.ResidualScripted: {scale: 0.3}
      success_key: is_success     # the info key that says an episode succeeded
      torch_threads: 1            # torch.set_num_threads during training and evaluation
      n_steps: 256                # ... any argument of stable_baselines3.PPO
      policy_kwargs: {net_arch: [64, 64]}

Unknown keys, an algorithm the file does not have, or a value of the wrong type raise ``ValueError`` naming them.
"""

from __future__ import annotations

import copy
import importlib
import inspect
import os
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml

ALGOS = ("ppo", "sac", "dqn")
VEC_ENVS = ("dummy", "subproc")
SETTINGS = ("n_timesteps", "policy", "n_envs", "vec_env", "env_kwargs", "env_wrapper", "success_key", "torch_threads")
"""Keys of a section that the trainer reads; every other key goes to the algorithm's constructor."""


def algo_class(algo: str):
    """The stable-baselines3 class of ``algo``."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}; valid: {', '.join(ALGOS)}")
    try:
        import stable_baselines3 as sb3
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("RL baselines need stable-baselines3: pip install 'scoop_gym[rl]'") from exc
    return {"ppo": sb3.PPO, "sac": sb3.SAC, "dqn": sb3.DQN}[algo]


def hyperparams_path(env_id: str) -> Path:
    """The shipped YAML of ``env_id``."""
    import scoop_gym

    if env_id not in scoop_gym.ENV_IDS:
        raise ValueError(f"unknown env {env_id!r}; valid: {', '.join(scoop_gym.ENV_IDS)}")
    return Path(str(files("scoop_gym.agents.rl") / "hyperparams" / f"{env_id}.yml"))


def import_dotted(path: str):
    """``"package.module.Name"`` -> the object; a clear ``ValueError`` if it does not exist."""
    module, _, name = str(path).rpartition(".")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError, ValueError):
        raise ValueError(f"cannot import {path!r} (expected a dotted path like package.module.Name)") from None


def load_hyperparams(env_id: str, algo: str, path: str | os.PathLike | None = None,
                     overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """The checked section ``algo`` of the YAML for ``env_id`` (the shipped one unless ``path``), with ``overrides``
    (key → value, e.g. from ``--hyperparams n_steps=128``; a value of None deletes a key)."""
    algo_class(algo)
    yaml_path = Path(path) if path is not None else hyperparams_path(env_id)
    if not yaml_path.is_file():
        raise FileNotFoundError(f"no hyperparameter file for {env_id}: {yaml_path}")
    try:
        content = yaml.safe_load(yaml_path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ValueError(f"{yaml_path}: not valid YAML ({' '.join(str(exc).split())})") from None
    if not isinstance(content, dict):
        raise ValueError(f"{yaml_path}: the top level must be a mapping of algorithm -> settings")
    if algo not in content:
        raise ValueError(f"{yaml_path} has no section {algo!r}; it has: {', '.join(map(str, content)) or 'none'}")
    section = copy.deepcopy(content[algo])
    if not isinstance(section, dict):
        raise ValueError(f"{yaml_path}: section {algo!r} must be a mapping")
    for key, value in (overrides or {}).items():
        if value is None:
            section.pop(key, None)
        else:
            section[key] = value
    return check_hyperparams(section, algo, where=f"{yaml_path} [{algo}]")


def check_hyperparams(section: dict[str, Any], algo: str, where: str = "hyperparams") -> dict[str, Any]:
    """Validate one section; returns it with defaults filled in."""
    cls = algo_class(algo)
    hp = {"policy": "MlpPolicy", "n_envs": 1, "vec_env": "dummy", "env_kwargs": {}, "env_wrapper": [],
          "success_key": "is_success", "torch_threads": 1, **section}
    if "n_timesteps" not in hp:
        raise ValueError(f"{where}: n_timesteps is missing")
    n = hp["n_timesteps"]
    if isinstance(n, bool) or not isinstance(n, int | float) or n < 1:
        raise ValueError(f"{where}: n_timesteps must be a positive number of env steps, got {n!r}")
    hp["n_timesteps"] = int(n)
    if isinstance(hp["n_envs"], bool) or not isinstance(hp["n_envs"], int) or hp["n_envs"] < 1:
        raise ValueError(f"{where}: n_envs must be a positive int, got {hp['n_envs']!r}")
    if hp["vec_env"] not in VEC_ENVS:
        raise ValueError(f"{where}: vec_env must be one of {', '.join(VEC_ENVS)}, got {hp['vec_env']!r}")
    if not isinstance(hp["env_kwargs"], dict):
        raise ValueError(f"{where}: env_kwargs must be a mapping, got {hp['env_kwargs']!r}")
    wrappers = hp["env_wrapper"] or []
    if isinstance(wrappers, str | dict):
        wrappers = [wrappers]
    checked = []
    for w in wrappers:
        name, kwargs = (w, {}) if isinstance(w, str) else (next(iter(w.items())) if isinstance(w, dict)
                                                             and len(w) == 1 else (None, None))
        if name is None or not isinstance(kwargs or {}, dict):
            raise ValueError(f"{where}: env_wrapper entries are 'dotted.Name' or {{dotted.Name: {{kwargs}}}}, "
                             f"got {w!r}")
        import_dotted(name)
        checked.append({name: dict(kwargs or {})})
    hp["env_wrapper"] = checked
    t = hp["torch_threads"]
    if isinstance(t, bool) or not isinstance(t, int) or t < 1:
        raise ValueError(f"{where}: torch_threads must be a positive int, got {t!r}")
    if not isinstance(hp["success_key"], str):
        raise ValueError(f"{where}: success_key must be a string, got {hp['success_key']!r}")
    allowed = set(inspect.signature(cls.__init__).parameters) - {"self", "env", "policy", "seed", "tensorboard_log",
                                                                 "verbose", "device", "_init_setup_model"}
    unknown = sorted(set(hp) - set(SETTINGS) - allowed)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {', '.join(unknown)} for {cls.__name__}; the settings are "
                         f"{', '.join(SETTINGS)} and the constructor takes {', '.join(sorted(allowed))}")
    pk = hp.get("policy_kwargs")
    if pk is not None:
        if not isinstance(pk, dict):
            raise ValueError(f"{where}: policy_kwargs must be a mapping, got {pk!r}")
        if isinstance(pk.get("features_extractor_class"), str):
            import_dotted(pk["features_extractor_class"])
    return hp


def algo_kwargs(hp: dict[str, Any]) -> dict[str, Any]:
    """The constructor arguments of a checked section (classes resolved from their dotted names)."""
    kwargs = {k: copy.deepcopy(v) for k, v in hp.items() if k not in SETTINGS}
    pk = kwargs.get("policy_kwargs")
    if pk and isinstance(pk.get("features_extractor_class"), str):
        pk["features_extractor_class"] = import_dotted(pk["features_extractor_class"])
    return kwargs


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """``["n_steps=128", "env_wrapper=null"]`` -> ``{"n_steps": 128, "env_wrapper": None}`` (values are YAML)."""
    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"expected KEY=VALUE, got {item!r}")
        try:
            out[key.strip()] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ValueError(f"{key}: value {value!r} is not valid YAML") from None
    return out
