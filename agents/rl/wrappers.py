"""Env wrappers named by the hyperparameter files (``env_wrapper``)."""

from __future__ import annotations

from collections.abc import Sequence

import gymnasium as gym
import numpy as np

from scoop_gym.control.scripted import ControllerGains, ScoopGraspController


class ResidualScripted(gym.Wrapper):
    """Residual policy learning on ``ScoopGrasp-v0`` (Johannink et al., "Residual Reinforcement Learning for Robot
    Control", ICRA 2019): the env action is ``clip(scripted(obs) + scale · a, -1, 1)``.

    The scripted part is :class:`~scoop_gym.control.scripted.ScoopGraspController` on the same observation; the
    agent's action ``a`` is a ``Box(-1, 1, (4,))`` correction (wrist velocity and closure, scaled by ``scale``), and
    the agent sees the env's observation unchanged. With ``a = 0`` the episode is the scripted controller's,
    exactly. ``info["scripted_action"]`` holds the scripted part of the last step.

    Args:
        env: a ``ScoopGrasp-v0`` env (state or voxel observations).
        scale: size of the residual relative to the action range, in (0, 1] (0.3: a correction of at most 30 %
            of full scale, so the scripted sequence survives early, random policies).
        gains: the scripted controller's gains (default ``ControllerGains()``).
    """

    def __init__(self, env: gym.Env, scale: float = 0.3, gains: ControllerGains | None = None):
        super().__init__(env)
        if not 0.0 < float(scale) <= 1.0:
            raise ValueError(f"scale must be in (0, 1], got {scale!r}")
        if not isinstance(env.action_space, gym.spaces.Box) or env.action_space.shape != (4,):
            raise ValueError(f"ResidualScripted wraps ScoopGrasp-v0 (Box action of shape (4,)), got {env.action_space}")
        self.scale = float(scale)
        self.controller = ScoopGraspController(env.unwrapped.control_dt, gains)
        self._obs = None

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        self.controller.reset()
        self._obs = obs
        return obs, info

    def step(self, action):
        if self._obs is None:
            raise RuntimeError("call reset() before step()")
        scripted = np.asarray(self.controller(self._obs), dtype=np.float32)
        residual = np.asarray(action, dtype=np.float32).reshape(scripted.shape)
        obs, reward, terminated, truncated, info = self.env.step(np.clip(scripted + self.scale * residual, -1, 1))
        self._obs = obs
        info = {**info, "scripted_action": scripted}
        return obs, reward, terminated, truncated, info


class ScaleObservation(gym.ObservationWrapper):
    """Multiply a ``Box`` observation by fixed per-entry factors (e.g. metres → decimetres for ``ScoopDesign-v0``'s
    features), so a policy network sees inputs of order one without running statistics to save and restore."""

    def __init__(self, env: gym.Env, scale: Sequence[float]):
        super().__init__(env)
        space = env.observation_space
        self.factors = np.asarray(scale, dtype=np.float32)
        if not isinstance(space, gym.spaces.Box) or self.factors.shape != space.shape:
            raise ValueError(f"scale must have the observation's shape {getattr(space, 'shape', None)}, "
                             f"got {self.factors.shape}")
        if not np.all(np.isfinite(self.factors)) or np.any(self.factors <= 0):
            raise ValueError("scale factors must be finite and > 0")
        low, high = space.low * self.factors, space.high * self.factors
        self.observation_space = gym.spaces.Box(low, high, space.shape, np.float32)

    def observation(self, observation):
        return (np.asarray(observation, dtype=np.float32) * self.factors).astype(np.float32)
