"""ScoopDesign-v0: one design decision per episode, scored by the design objective."""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import EzPickle

from scoop_gym.design.space import SPACE_DIM, SPACE_FIELDS, from_unit_cube, scoop_of
from scoop_gym.envs import MAX_EPISODE_STEPS
from scoop_gym.grasp.quality import DEFAULT_QUALITY, QUALITY_METRICS
from scoop_gym.grasp.topgrasp import NOMINAL_GAP, TopGraspEvaluator
from scoop_gym.hands import get_hand
from scoop_gym.objects import ObjectSpec, resolve_objects
from scoop_gym.sim import DEFAULT_ENGINE, check_engine

FEATURES = ("height", "depth", "breadth", "half_x", "half_y", "cos_wall", "sin_wall", "mass", "gap")
"""Observation layout: object height, extent along the wall normal (depth) and along the wall
(breadth), footprint half extents in its resting frame (m), the wall direction γc in the
object's frame as (cos, sin), mass (kg) and gap (m)."""


class ScoopDesignEnv(gym.Env, EzPickle):
    """Choose a scoop design for an object that sits against a wall; one step per episode.

    ## Description
    The design problem of SPEC §2 as an env. Each episode draws an object–wall pair: an
    object of ``objects`` and a wall direction γc in the object's frame. The agent answers
    with one design ``x = [δx, δy, l, w, γs, γh]`` (the scoop and the hand's rotation about
    the vertical) and the episode ends.

    ## Action Space
    ``Box(-1, 1, (6,), float32)``: x mapped affinely from ``DESIGN_BOUNDS`` (and γh ∈
    [-π, π)) onto [-1, 1], in the order of :data:`scoop_gym.design.space.SPACE_FIELDS`.

    ## Observation Space
    ``Box(-inf, inf, (9,), float32)``: the pair's features :data:`FEATURES` (SI units).

    ## Rewards
    ``objective="gii"`` (default): the quasi-static design objective ``GII + 1/(1 + Δγ)``
    of :class:`scoop_gym.grasp.topgrasp.TopGraspEvaluator` (0 for an infeasible design, at
    most 2). ``objective="rollout"``: the success rate of ``rollout_trials`` scripted
    ScoopGrasp-v0 trials of the design on the pair (slow: about 0.3–0.7 s per trial).

    ## Starting State
    Object drawn uniformly from ``objects``, γc uniformly from [0, 2π) unless ``wall_angle``
    is given.

    ## Episode End
    Terminated after the one step. Another ``step()`` raises ``RuntimeError`` until ``reset()``; to score
    another design for the same pair, reset with the same seed (or ``options={"object": ..., "wall_angle": ...}``).
    The id is registered with ``max_episode_steps=1`` (:data:`scoop_gym.envs.MAX_EPISODE_STEPS`): through
    ``gym.make``, Gymnasium's ``TimeLimit`` also sets ``truncated`` on that step; ``terminated`` is what says the
    episode is complete (no value to bootstrap).

    ## Arguments
    - ``hand``: ``"ssg"`` or ``"softhand"``.
    - ``objects``: a set name (default ``"design"``), object names, a YAML path, or specs.
    - ``wall_angle``: γc in rad, or None to draw it per reset.
    - ``objective``: ``"gii"`` or ``"rollout"``; ``quality``: the quasi-static index
      (``"gii"``, ``"min_singular_value"``, ``"ferrari_canny"``); ``rollout_trials``: trials per
      design with ``objective="rollout"``.
    - ``gap``: object-to-wall distance of the quasi-static model, m.
    - ``engine``: the physics engine of the rollout objective's trials, ``"pybullet"`` (default) or ``"mujoco"``.

    ``info`` holds ``feasible``, ``reason``, ``quality``, ``alignment`` (Δγ, rad), the design
    (SI) and the pair; with ``objective="rollout"`` also ``rollout_success``, the trials' success rate (the
    reward).

    ## Version History
    - v0: initial release. Since then, without a version bump (rewards and episodes unchanged): registered
      with ``max_episode_steps=1``; a ``step()`` after the episode's end raises instead of scoring another
      design for the same pair.
    """

    metadata = {"render_modes": []}

    def __init__(self, hand: str = "ssg", objects: Any = "design", wall_angle: float | None = None,
                 objective: str = "gii", quality: str = DEFAULT_QUALITY, rollout_trials: int = 3,
                 gap: float = NOMINAL_GAP, render_mode: str | None = None, engine: str = DEFAULT_ENGINE):
        EzPickle.__init__(self, hand, objects, wall_angle, objective, quality, rollout_trials, gap, render_mode,
                          engine)
        self.engine = check_engine(engine)
        self.hand_name = get_hand(hand).name
        self.objects: list[ObjectSpec] = resolve_objects(objects)
        if wall_angle is not None and not math.isfinite(float(wall_angle)):
            raise ValueError(f"wall_angle must be a finite angle in rad or None, got {wall_angle!r}")
        self.wall_angle = None if wall_angle is None else float(wall_angle)
        if objective not in ("gii", "rollout"):
            raise ValueError(f"objective must be 'gii' or 'rollout', got {objective!r}")
        if quality not in QUALITY_METRICS:
            raise ValueError(f"unknown quality {quality!r}; valid: {', '.join(QUALITY_METRICS)}")
        if int(rollout_trials) < 1:
            raise ValueError(f"rollout_trials must be >= 1, got {rollout_trials}")
        if render_mode is not None:
            raise ValueError(f"ScoopDesign-v0 renders nothing; render_mode must be None, got {render_mode!r}")
        self.objective, self.quality, self.rollout_trials = objective, quality, int(rollout_trials)
        self.gap = float(gap)
        self.render_mode = None
        self.action_space = gym.spaces.Box(-1.0, 1.0, (SPACE_DIM,), np.float32)
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (len(FEATURES),), np.float32)
        self._pair: tuple[ObjectSpec, float] | None = None
        self._steps = 0  # steps since reset; the episode is MAX_EPISODE_STEPS["ScoopDesign-v0"] (one) long
        self._evaluators: dict[tuple[ObjectSpec, float], TopGraspEvaluator] = {}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"object", "wall_angle"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; use object, wall_angle")
        rng = self.np_random
        objects = resolve_objects(options["object"]) if "object" in options else self.objects
        obj = objects[int(rng.integers(len(objects)))]
        angle = options.get("wall_angle", self.wall_angle)
        angle = float(rng.uniform(0.0, 2 * math.pi)) if angle is None else float(angle)
        self._pair = (obj, angle)
        self._steps = 0
        return self._features(obj, angle), {"object": obj.name, "wall_angle": angle}

    def step(self, action):
        if self._pair is None:
            raise RuntimeError("call reset() before step()")
        if self._steps >= MAX_EPISODE_STEPS["ScoopDesign-v0"]:
            raise RuntimeError("ScoopDesign-v0: the episode ended with its one step (one design per pair); "
                               "call reset() before step() (the same seed gives the same pair)")
        a = np.asarray(action, dtype=float)
        if a.shape != (SPACE_DIM,):
            raise ValueError(f"action must have shape ({SPACE_DIM},), got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"action must be finite, got {a.tolist()}")
        self._steps += 1
        obj, angle = self._pair
        x = from_unit_cube((np.clip(a, -1.0, 1.0) + 1.0) / 2.0)
        verdict = self._evaluator(obj, angle).evaluate(x)
        if self.objective == "gii":
            reward = verdict.objective
        else:
            from scoop_gym.trials import pair_success_rate

            reward = pair_success_rate(self.hand_name, scoop_of(x), obj, angle, self.rollout_trials,
                                       seed=int(self.np_random.integers(2**31)), engine=self.engine)
        info = {"object": obj.name, "wall_angle": angle, "feasible": verdict.feasible, "reason": verdict.reason,
                "quality": verdict.quality, "alignment": verdict.alignment,
                "design": {**scoop_of(x).to_dict(), "gamma_h": float(x[5])},
                "objective": self.objective}
        if self.objective == "rollout":
            info["rollout_success"] = float(reward)  # the trials' success rate: the learning curve's measure
        obs = self._features(obj, angle)
        return obs, float(reward), True, False, info

    def _evaluator(self, obj: ObjectSpec, angle: float) -> TopGraspEvaluator:
        key = (obj, angle)
        if key not in self._evaluators:
            if len(self._evaluators) > 256:
                self._evaluators.clear()
            self._evaluators[key] = TopGraspEvaluator(self.hand_name, obj, angle, self.gap, quality=self.quality)
        return self._evaluators[key]

    def _features(self, obj: ObjectSpec, angle: float) -> np.ndarray:
        hull = obj.hull_points()
        u = np.array([math.cos(angle), math.sin(angle), 0.0])
        v = np.array([-u[1], u[0], 0.0])
        along_u, along_v = hull @ u, hull @ v
        hx, hy = obj.footprint_half_extents
        return np.array([obj.height, np.ptp(along_u), np.ptp(along_v), hx, hy, u[0], u[1], obj.mass, self.gap],
                        dtype=np.float32)


__all__ = ["FEATURES", "SPACE_FIELDS", "ScoopDesignEnv"]
