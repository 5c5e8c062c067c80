"""ScoopSelect-v0: pick which scoop to mount from a voxel grid; one grasp trial per episode."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from scoop_gym.control.scripted import ScoopGraspController
from scoop_gym.design import CATALOGS, resolve_scoop_list
from scoop_gym.envs import MAX_EPISODE_STEPS
from scoop_gym.envs.scoop_grasp import VOXEL_SHAPE, ScoopGraspEnv
from scoop_gym.hands import get_hand
from scoop_gym.jsonl import read_jsonl
from scoop_gym.perception.voxels import unpack_grid
from scoop_gym.rollout import run_episode
from scoop_gym.sim import DEFAULT_ENGINE


class ScoopSelectEnv(gym.Env, EzPickle):
    """Choose the scoop for the object in view; the reward is whether the scripted grasp then succeeds.

    ## Description
    The selection step of SPEC §2 as a one-step env. Each episode draws a scene as
    ``ScoopGrasp-v0`` does (object, wall angle, pose, friction and mass randomization); the
    agent sees the voxel grid of object and wall from the simulated depth camera, picks one
    scoop of the hand's catalog, and the reference controller performs the scoop grasp with
    it on that very scene.

    ## Action Space
    ``Discrete(N)``: the index of a scoop in ``scoops`` (``info["scoops"]`` lists the names).

    ## Observation Space
    ``Box(0, 1, (1, 32, 32, 32), float32)``: the one-channel occupancy grid of ``ScoopGrasp-v0``'s
    ``obs_mode="voxel"`` (0.32 m cube, x into the wall, z up); with ``dataset``, ``(1, G, G, G)`` for
    the dataset's grid size ``G``.

    ## Rewards
    1 if the grasp succeeds, else 0. With ``dataset``: 1 with the measured success rate of the
    chosen scoop on the replayed scene (a Bernoulli draw from ``self.np_random``), else 0.

    ## Starting State
    Live (default): a new scene as ``ScoopGrasp-v0`` draws it. With ``dataset``: one of the
    dataset's scenes drawn uniformly, and one of its stored grids (the scene's own or an
    augmented copy) drawn uniformly.

    ## Episode End
    Terminated after the one step (a full dynamic trial, about 0.3–0.7 s of compute; about
    0.1 ms with ``dataset``). Another ``step()`` raises ``RuntimeError`` until ``reset()``; to try
    another scoop on the same scene, reset with the same seed.
    The id is registered with ``max_episode_steps=1`` (:data:`scoop_gym.envs.MAX_EPISODE_STEPS`): through
    ``gym.make``, Gymnasium's ``TimeLimit`` also sets ``truncated`` on that step; ``terminated`` is what says the
    episode is complete (no value to bootstrap).

    ## Arguments
    - ``hand``: ``"ssg"`` or ``"softhand"``.
    - ``scoops``: what ``--scoops`` takes (names, ``none``, catalog JSON paths); default the
      hand's whole catalog (SSG: 1A, 1B, 1C, OS; SoftHand: 2A–2D).
    - ``objects``: a set name (default ``"training"``), object names, a YAML path.
    - ``wall_angle``: γc in rad, or None to draw it per reset.
    - ``randomize``: the scene randomization of ``ScoopGrasp-v0``.
    - ``dataset``: a folder written by ``scoop-gym collect`` (``dataset.json`` + ``entries.jsonl``,
      format in :mod:`scoop_gym.agents.selector.data`), or None (default, live trials). With a
      dataset the env replays its scenes instead of simulating: the observation is a stored grid
      and the reward a draw from the stored rate (tabulated mode, for training learners that need
      many episodes). ``hand`` must be the dataset's hand and ``scoops`` (if given) its scoop
      names in its order; ``objects``, ``wall_angle`` and ``randomize`` are then unused.
    - ``engine``: the physics engine of the live trials, ``"pybullet"`` (default) or ``"mujoco"``.

    ``info`` after the step holds ``is_success``, ``failure_reason``, ``scoop`` and ``steps``
    (with ``dataset``: ``is_success``, ``scoop``, ``rate`` (the stored rate), ``scene``
    (index of the entry, in key order), ``object`` and ``wall_angle``).

    ## Version History
    - v0: initial release. Since then, without a version bump (live mode unchanged): the
      ``dataset`` argument (tabulated mode); registered with ``max_episode_steps=1``; a ``step()`` after
      the episode's end raises instead of trying another scoop on the same scene.
    """

    metadata = {"render_modes": []}

    def __init__(self, hand: str = "ssg", scoops: Any = None, objects: Any = "training",
                 wall_angle: float | None = None, randomize: bool = True, render_mode: str | None = None,
                 dataset: str | os.PathLike | None = None, engine: str = DEFAULT_ENGINE):
        EzPickle.__init__(self, hand, scoops, objects, wall_angle, randomize, render_mode, dataset, engine)
        self.hand_name = get_hand(hand).name
        if render_mode is not None:
            raise ValueError(f"ScoopSelect-v0 renders nothing; render_mode must be None, got {render_mode!r}")
        self.render_mode = None
        self._trial_seed: int | None = None
        self._steps = 0  # steps since reset; the episode is MAX_EPISODE_STEPS["ScoopSelect-v0"] (one) long
        self.table: _Table | None = None
        if dataset is not None:
            self.table = _read_table(dataset)
            if self.table.hand != self.hand_name:
                raise ValueError(f"dataset {str(dataset)!r} is for hand {self.table.hand!r}, not {self.hand_name!r}")
            if scoops is not None:
                names = [name for name, _ in resolve_scoop_list(self.hand_name, scoops)]
                if names != self.table.scoops:
                    raise ValueError(f"scoops {names} do not match the dataset's scoops {self.table.scoops} "
                                     "(same names, same order)")
            self.scoops = [(name, None) for name in self.table.scoops]
            self.grasp = None
            self.action_space = gym.spaces.Discrete(len(self.scoops))
            self.observation_space = gym.spaces.Box(0.0, 1.0, (1,) + (self.table.size,) * 3, np.float32)
            self._scene: tuple[int, int] | None = None
            return
        if scoops is None:
            scoops = ",".join(CATALOGS[self.hand_name])
        self.scoops = resolve_scoop_list(self.hand_name, scoops)
        if not self.scoops:
            raise ValueError("ScoopSelect-v0 needs at least one scoop to choose from")
        self.grasp = ScoopGraspEnv(hand=self.hand_name, scoop=None, object=objects, wall_angle=wall_angle,
                                   randomize=randomize, obs_mode="voxel", engine=engine)
        self.action_space = gym.spaces.Discrete(len(self.scoops))
        self.observation_space = gym.spaces.Box(0.0, 1.0, VOXEL_SHAPE, np.float32)

    @property
    def scoop_names(self) -> list[str]:
        return [name for name, _ in self.scoops]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"ScoopSelect-v0 takes no reset options, got {sorted(options)}")
        self._steps = 0
        if self.table is not None:
            scene = int(self.np_random.integers(len(self.table.rows)))
            grid = int(self.np_random.integers(len(self.table.rows[scene]["grids"])))
            self._scene = (scene, grid)
            row = self.table.rows[scene]
            return self.table.grid(scene, grid), {"object": row["object"], "wall_angle": row["wall_angle"],
                                                  "scoops": self.scoop_names, "scene": scene}
        # The scene of this episode: the grasp env rebuilds it from this seed for the chosen scoop.
        self._trial_seed = int(self.np_random.integers(2**31))
        obs, info = self.grasp.reset(seed=self._trial_seed, options={"scoop": None})
        return obs["voxels"], {"object": info["object"], "wall_angle": info["wall_angle"],
                               "scoops": self.scoop_names}

    def step(self, action):
        if (self._scene if self.table is not None else self._trial_seed) is None:
            raise RuntimeError("call reset() before step()")
        if self._steps >= MAX_EPISODE_STEPS["ScoopSelect-v0"]:
            raise RuntimeError("ScoopSelect-v0: the episode ended with its one step (one scoop choice per scene); "
                               "call reset() before step() (the same seed gives the same scene)")
        if np.ndim(action) != 0 or action != int(action) or not 0 <= int(action) < len(self.scoops):
            raise ValueError(f"action must be a scoop index in [0, {len(self.scoops) - 1}], got {action!r}")
        self._steps += 1
        if self.table is not None:
            return self._step_table(int(action))
        name, design = self.scoops[int(action)]
        end = run_episode(self.grasp, ScoopGraspController(self.grasp.control_dt), seed=self._trial_seed,
                          options={"scoop": design})
        obs, info, steps, success = end.obs, end.info, end.steps, end.success
        return obs["voxels"], float(success), True, False, {
            "is_success": success, "failure_reason": info["failure_reason"], "scoop": name, "steps": steps,
            "object": info["object"], "wall_angle": info["wall_angle"], "scoops": self.scoop_names}

    def _step_table(self, action: int):
        scene, grid = self._scene
        row = self.table.rows[scene]
        rate = float(row["successes"][action]) / float(row["trials"])
        success = bool(self.np_random.random() < rate)
        return self.table.grid(scene, grid), float(success), True, False, {
            "is_success": success, "scoop": self.scoops[action][0], "rate": rate, "scene": scene,
            "object": row["object"], "wall_angle": row["wall_angle"], "scoops": self.scoop_names}

    def close(self):
        if self.grasp is not None:
            self.grasp.close()


class _Table:
    """The scenes of a ``scoop-gym collect`` dataset, grids unpacked on demand (format: module doc of
    :mod:`scoop_gym.agents.selector.data`; read here because ``scoop_gym`` does not import ``agents``)."""

    def __init__(self, hand: str, scoops: list[str], size: int, rows: list[dict]):
        self.hand, self.scoops, self.size, self.rows = hand, scoops, size, rows
        self._cache: dict[tuple[int, int], np.ndarray] = {}

    def grid(self, scene: int, index: int) -> np.ndarray:
        key = (scene, index)
        if key not in self._cache:
            grid = unpack_grid(self.rows[scene]["grids"][index], self.size)
            self._cache[key] = grid[None].astype(np.float32)
        return self._cache[key].copy()


def _read_table(folder: str | os.PathLike) -> _Table:
    folder = Path(folder)
    settings_path = folder / "dataset.json"
    if not settings_path.is_file():
        raise FileNotFoundError(f"no dataset.json in dataset folder {str(folder)!r} (write one with scoop-gym collect)")
    settings = json.loads(settings_path.read_text(encoding="utf-8"))
    try:
        hand, scoops, size = settings["hand"], list(settings["scoops"]), int(settings["grid"]["size"])
    except (KeyError, TypeError) as exc:
        raise ValueError(f"{settings_path}: not a scoop-gym collect dataset (missing {exc})") from None
    # Sorted by key, as agents.selector.data.load_dataset: scene indices do not depend on the finishing order.
    rows = sorted(read_jsonl(folder / "entries.jsonl", "key"), key=lambda row: row["key"])
    if not rows:
        raise ValueError(f"dataset {str(folder)!r} has no entries yet")
    for row in rows:
        if len(row["successes"]) != len(scoops) or int(row["trials"]) < 1 or not row["grids"]:
            raise ValueError(f"dataset {str(folder)!r}: entry {row['key']!r} does not match its {len(scoops)} "
                             "scoops, or has no trials or no grids")
    return _Table(get_hand(hand).name, scoops, size, rows)
