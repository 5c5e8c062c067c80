"""Reference policies of the ``control`` and ``select`` tracks, each with SB3's ``predict`` (as
:mod:`scoop_gym.agents.rl.baselines`' are, and reusing them where they exist).

* ``random``, ``scripted`` — :class:`~scoop_gym.agents.rl.baselines.RandomPolicy` (seeded by the run's seed),
  :class:`~scoop_gym.agents.rl.baselines.ScriptedPolicy`;
* ``best-constant`` — always the scoop with the best mean rate over the dataset's scenes
  (:func:`~scoop_gym.agents.rl.baselines.best_average_scoop`);
* ``cnn`` — the supervised selector's top pick (:class:`~scoop_gym.agents.rl.baselines.SelectorPolicy`);
* ``nearest-grid`` — :class:`NearestGridPolicy`: the best scoop of the dataset scene whose voxel grid is nearest
  (Hamming distance) to the observed one;
* ``oracle`` — :class:`OraclePolicy`: tries every scoop on the episode's very scene and picks one that succeeds.
"""

from __future__ import annotations

import os

import numpy as np
from scoop_gym.agents.rl.baselines import (
    FixedPolicy,
    RandomPolicy,
    ScriptedPolicy,
    SelectorPolicy,
    _Policy,
    best_average_scoop,
)


class NearestGridPolicy(_Policy):
    """Nearest neighbour on the observation: the training scene (un-augmented grid) with the fewest differing
    voxels, and its best measured scoop (ties toward the scoop best on average, as
    :func:`scoop_gym.agents.selector.evaluate.evaluate_selection`'s nearest neighbour breaks them)."""

    def __init__(self, venv, dataset: str | os.PathLike):
        from scoop_gym.agents.selector.data import load_dataset

        super().__init__(venv)
        data = load_dataset(dataset)
        keep = ~data.augmented
        self.grids = data.X[keep].reshape(int(keep.sum()), -1) > 0.5
        Y = data.Y[keep]
        self.best = (Y + 1e-6 * Y.mean(axis=0)).argmax(axis=1)

    def act(self, i, obs):
        grid = np.asarray(obs).reshape(-1) > 0.5
        if grid.shape[0] != self.grids.shape[1]:
            raise ValueError(f"observed grid has {grid.shape[0]} cells, the dataset's {self.grids.shape[1]}")
        return int(self.best[int(np.argmin((self.grids != grid).sum(axis=1)))])


class OraclePolicy(_Policy):
    """The live ``ScoopSelect-v0`` oracle: for the current scene, run the scripted grasp with each scoop in
    catalog order (the env's own trial, same seed, so the same outcome the step will have) and pick the first
    that succeeds (scoop 0 when none does). Costs one trial per scoop tried on top of the episode's own.

    Reads the env's episode seed and scoops (``_trial_seed``, ``scoops``, ``grasp``): live mode only.
    """

    def act(self, i, obs):
        from scoop_gym.control.scripted import ScoopGraspController
        from scoop_gym.rollout import run_episode

        env = self.venv.envs[i].unwrapped
        if getattr(env, "table", None) is not None or env._trial_seed is None:
            raise ValueError("the oracle reference needs live ScoopSelect-v0 episodes (dataset=null), after reset")
        for j, (_, design) in enumerate(env.scoops):
            end = run_episode(env.grasp, ScoopGraspController(env.grasp.control_dt), seed=env._trial_seed,
                              options={"scoop": design})
            if end.success:
                return j
        return 0


def make_policy(name: str, venv, seed: int, paths: dict[str, str]):
    """The reference policy ``name`` on ``venv`` (one env); ``paths``: the ``dataset`` and ``selector`` files of
    the ``select`` track."""
    if name == "random":
        return RandomPolicy(venv, seed)
    if name == "scripted":
        return ScriptedPolicy(venv)
    if name == "best-constant":
        return FixedPolicy(venv, best_average_scoop(paths["dataset"])[0])
    if name == "nearest-grid":
        return NearestGridPolicy(venv, paths["dataset"])
    if name == "cnn":
        return SelectorPolicy(venv, paths["selector"], venv.get_attr("scoop_names")[0])
    if name == "oracle":
        return OraclePolicy(venv)
    raise ValueError(f"unknown reference policy {name!r}")
