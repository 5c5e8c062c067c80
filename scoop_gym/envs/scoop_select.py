"""ScoopSelect-v0: pick which scoop to mount from a voxel grid; one grasp trial per episode."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from scoop_gym.control.scripted import ScoopGraspController
from scoop_gym.design import CATALOGS, resolve_scoop_list
from scoop_gym.envs.scoop_grasp import VOXEL_SHAPE, ScoopGraspEnv
from scoop_gym.hands import get_hand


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
    ``obs_mode="voxel"`` (0.32 m cube, x into the wall, z up).

    ## Rewards
    1 if the grasp succeeds, else 0.

    ## Episode End
    Terminated after the one step (a full dynamic trial, about 0.3–0.7 s of compute).

    ## Arguments
    - ``hand``: ``"ssg"`` or ``"softhand"``.
    - ``scoops``: what ``--scoops`` takes (names, ``none``, catalog JSON paths); default the
      hand's whole catalog (SSG: 1A, 1B, 1C, OS; SoftHand: 2A–2D).
    - ``objects``: a set name (default ``"training"``), object names, a YAML path.
    - ``wall_angle``: γc in rad, or None to draw it per reset.
    - ``randomize``: the scene randomization of ``ScoopGrasp-v0``.

    ``info`` after the step holds ``is_success``, ``failure_reason``, ``scoop`` and ``steps``.

    ## Version History
    - v0: initial release.
    """

    metadata = {"render_modes": []}

    def __init__(self, hand: str = "ssg", scoops: Any = None, objects: Any = "training",
                 wall_angle: float | None = None, randomize: bool = True, render_mode: str | None = None):
        EzPickle.__init__(self, hand, scoops, objects, wall_angle, randomize, render_mode)
        self.hand_name = get_hand(hand).name
        if scoops is None:
            scoops = ",".join(CATALOGS[self.hand_name])
        self.scoops = resolve_scoop_list(self.hand_name, scoops)
        if not self.scoops:
            raise ValueError("ScoopSelect-v0 needs at least one scoop to choose from")
        if render_mode is not None:
            raise ValueError(f"ScoopSelect-v0 renders nothing; render_mode must be None, got {render_mode!r}")
        self.render_mode = None
        self.grasp = ScoopGraspEnv(hand=self.hand_name, scoop=None, object=objects, wall_angle=wall_angle,
                                   randomize=randomize, obs_mode="voxel")
        self.action_space = gym.spaces.Discrete(len(self.scoops))
        self.observation_space = gym.spaces.Box(0.0, 1.0, VOXEL_SHAPE, np.float32)
        self._trial_seed: int | None = None

    @property
    def scoop_names(self) -> list[str]:
        return [name for name, _ in self.scoops]

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if options:
            raise ValueError(f"ScoopSelect-v0 takes no reset options, got {sorted(options)}")
        # The scene of this episode: the grasp env rebuilds it from this seed for the chosen scoop.
        self._trial_seed = int(self.np_random.integers(2**31))
        obs, info = self.grasp.reset(seed=self._trial_seed, options={"scoop": None})
        return obs["voxels"], {"object": info["object"], "wall_angle": info["wall_angle"],
                               "scoops": self.scoop_names}

    def step(self, action):
        if self._trial_seed is None:
            raise RuntimeError("call reset() before step()")
        if np.ndim(action) != 0 or action != int(action) or not 0 <= int(action) < len(self.scoops):
            raise ValueError(f"action must be a scoop index in [0, {len(self.scoops) - 1}], got {action!r}")
        name, design = self.scoops[int(action)]
        obs, info = self.grasp.reset(seed=self._trial_seed, options={"scoop": design})
        controller = ScoopGraspController(self.grasp.control_dt)
        steps = 0
        while True:
            obs, _, terminated, truncated, info = self.grasp.step(controller(obs))
            steps += 1
            if terminated or truncated:
                break
        success = bool(info["is_success"])
        # The scene stays: a step after the end tries another scoop on the same scene.
        return obs["voxels"], float(success), True, False, {
            "is_success": success, "failure_reason": info["failure_reason"], "scoop": name, "steps": steps,
            "object": info["object"], "wall_angle": info["wall_angle"], "scoops": self.scoop_names}

    def close(self):
        self.grasp.close()
