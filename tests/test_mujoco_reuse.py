"""A kept MuJoCo scene rewritten for a new episode is the model a fresh compile gives, and rolls out the same.

The MuJoCo world keeps its compiled scenes and, for an episode with the same object, hand and scoop, writes the
episode's values into one of them (scoop_gym.sim.mujoco.reuse) instead of compiling. Here one env keeps scenes and
one compiles every episode; every field of the two models must agree bit for bit after each reset, and so must
every observation, reward and ``info`` of the episodes.
"""

from __future__ import annotations

import hashlib
import json

import numpy as np
import pytest

from scoop_gym.control.scripted import ScoopGraspController
from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
from scoop_gym.objects import get_object
from scoop_gym.rollout import run_episode

# A primitive, a convex hull and a concave object of convex parts; each comes back, so scenes are reused.
OBJECTS = ["tea_box", "plush_toy", "coffee_mug"]


def model_fields(model) -> dict[str, bytes]:
    """Every array and number of an ``MjModel`` and of its option, statistics and visual structs, as bytes."""
    out = {}
    for owner, prefix in ((model, ""), (model.opt, "opt."), (model.stat, "stat."), (model.vis, "vis.")):
        for name in dir(owner):
            if name.startswith("_"):
                continue
            try:
                value = getattr(owner, name)
            except Exception:  # noqa: BLE001 (properties some structs cannot read out)
                continue
            if isinstance(value, (np.ndarray, int, float)):
                out[prefix + name] = np.asarray(value).tobytes()
    return out


def episode_digest(env, seed: int, obj) -> str:
    obs, info = env.reset(seed=seed, options={"object": obj})
    digest = hashlib.sha256(obs.tobytes())

    def record(steps, action, obs, reward, info):
        digest.update(obs.tobytes())
        digest.update(np.float64(reward).tobytes())
        digest.update(json.dumps(info, sort_keys=True, default=str).encode())

    run_episode(env, ScoopGraspController(env.control_dt), start=(obs, info), on_step=record)
    return digest.hexdigest()


@pytest.mark.parametrize("hand, scoop", [("ssg", "OS"), ("softhand", "2B"), ("softhand", None)])
def test_a_kept_scene_is_the_compiled_model_and_rolls_out_the_same(hand, scoop):
    kept = ScoopGraspEnv(hand=hand, scoop=scoop, engine="mujoco")
    fresh = ScoopGraspEnv(hand=hand, scoop=scoop, engine="mujoco")
    fresh.world.kept_scenes = 0
    try:
        for k in range(2 * len(OBJECTS)):
            obj = get_object(OBJECTS[k % len(OBJECTS)])
            seed = 10 + k  # a new wall angle, gap, mass and friction each time
            fresh.reset(seed=seed, options={"object": obj})
            kept.reset(seed=seed, options={"object": obj})
            a, b = model_fields(kept.world.model), model_fields(fresh.world.model)
            assert a.keys() == b.keys()
            assert [name for name in a if a[name] != b[name]] == [], f"episode {k}: {obj.name}"
            assert episode_digest(kept, seed, obj) == episode_digest(fresh, seed, obj), f"episode {k}: {obj.name}"
        # Every episode after each object's first rewrote its kept scene (twice: the check above resets again).
        assert kept.world.scenes_reused == 4 * len(OBJECTS) - len(OBJECTS)
        assert fresh.world.scenes_reused == 0
    finally:
        kept.close()
        fresh.close()


def test_a_world_keeps_its_latest_scenes_up_to_its_limit():
    env = ScoopGraspEnv(hand="ssg", scoop="OS", engine="mujoco")
    env.world.kept_scenes = 4
    names = OBJECTS + ["drink_can", "foam_ball"]
    try:
        for k, name in enumerate(names[:3]):
            env.reset(seed=k, options={"object": get_object(name)})
        assert [scene.obj.name for scene in env.world._kept] == names[:3]  # under the limit: all kept
        for k, name in enumerate(names[3:]):
            env.reset(seed=3 + k, options={"object": get_object(name)})
        assert [scene.obj.name for scene in env.world._kept] == names[1:]  # the oldest dropped
        env.reset(seed=9, options={"object": get_object(names[0])})  # dropped: compiled again
        assert env.world.scenes_reused == 0
        env.reset(seed=10, options={"object": get_object(names[2])})
        assert env.world.scenes_reused == 1
        assert env.world._kept[-1].obj.name == names[2]  # the most recently used last
    finally:
        env.close()
