"""Every registered env: API checks, determinism, lifecycle, pickling, and clear errors for bad input."""

from __future__ import annotations

import math
import pickle
import re
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env as gym_check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import scoop_gym
from scoop_gym import ENV_IDS, ScoopGraspController
from scoop_gym.control.signals import Signals
from scoop_gym.sim import ENGINES

GRASP_ID = "ScoopGrasp-v0"
# Every env on both engines: the same contract (SPEC's engines paragraph).
ENGINE_CASES = [pytest.param(env_id, engine, id=f"{env_id}-{engine}") for env_id in ENV_IDS for engine in ENGINES]
_UNBOUNDED_BOX = re.compile(r"Box observation space (minimum|maximum) value is -?infinity")


def _make(env_id: str, **kwargs) -> gym.Env:
    return gym.make(env_id, **kwargs)


def _policy(env: gym.Env, seed: int):
    """The reference controller where one ships, else seeded random actions."""
    if env.spec is not None and env.spec.id == GRASP_ID:
        return ScoopGraspController(env.unwrapped.control_dt)
    env.action_space.seed(seed)
    return lambda obs: env.action_space.sample()


def _episode(env: gym.Env, policy, seed: int | None, max_steps: int = 400) -> list:
    """One episode from ``reset(seed=seed)``: the list of everything the env returned."""
    obs, info = env.reset(seed=seed)
    record = [(obs, info)]
    for _ in range(max_steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        record.append((obs, reward, terminated, truncated, info))
        if terminated or truncated:
            break
    return record


def _assert_identical(a, b, where: str = "") -> None:
    """Exact equality of nested episode records (arrays by value and dtype, floats bit for bit)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), where
        for k in a:
            _assert_identical(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, (list, tuple)):
        assert isinstance(b, (list, tuple)) and len(a) == len(b), f"{where}: lengths {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_identical(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape, where
        assert np.array_equal(a, b, equal_nan=True), where
    elif isinstance(a, float) and math.isnan(a):
        assert isinstance(b, float) and math.isnan(b), where
    else:
        assert a == b, f"{where}: {a!r} != {b!r}"


# -- every registered env ------------------------------------------------------------------------------
def test_env_ids_registered():
    assert GRASP_ID in ENV_IDS
    for env_id in ENV_IDS:
        assert env_id in gym.registry


@pytest.mark.parametrize(("env_id", "engine"), ENGINE_CASES)
def test_gymnasium_check_env(env_id, engine):
    env = _make(env_id, engine=engine)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            # The render check would open every declared mode, "human" (a GUI) included.
            gym_check_env(env.unwrapped, skip_render_check=True)
    finally:
        env.close()
    # Unbounded readings (forces, positions) are a deliberate observation space; any other checker
    # warning is a failure.
    messages = [str(w.message) for w in caught if not _UNBOUNDED_BOX.search(str(w.message))]
    assert not messages, messages


@pytest.mark.parametrize(("env_id", "engine"), ENGINE_CASES)
def test_sb3_check_env(env_id, engine):
    env = _make(env_id, engine=engine)
    try:
        sb3_check_env(env, warn=True)
    finally:
        env.close()


@pytest.mark.parametrize(("env_id", "engine"), ENGINE_CASES)
def test_same_seed_same_rollouts(env_id, engine):
    """Two envs, same seeds: identical episodes, also for the unseeded reset() that follows."""
    records = []
    for _ in range(2):
        env = _make(env_id, engine=engine)
        try:
            records.append([_episode(env, _policy(env, seed=11), seed=7),
                            _episode(env, _policy(env, seed=12), seed=None)])
        finally:
            env.close()
    _assert_identical(records[0], records[1], "episodes")
    first, second = records[0]
    if env_id == GRASP_ID:
        assert len(first) > 2, "the episode ended at once"
        assert not np.array_equal(first[0][0], first[-1][0]), "the observation never changed"
    else:  # one-step episodes: the two episodes' scenes differ
        assert len(first) == len(second) == 2
        assert not np.array_equal(first[0][0], second[0][0]), "reset() drew the same scene twice"


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_spec_carries_the_env_episode_length(env_id):
    # Tools that read the spec (time-limit wrappers, loggers, RL zoos) see the number the env itself ends on.
    from scoop_gym.envs import MAX_EPISODE_STEPS

    assert gym.spec(env_id).max_episode_steps == MAX_EPISODE_STEPS[env_id]
    env = _make(env_id)
    try:
        assert env.spec.max_episode_steps == MAX_EPISODE_STEPS[env_id]
        if env_id == GRASP_ID:
            assert env.unwrapped.max_episode_steps == MAX_EPISODE_STEPS[env_id]  # its own default
    finally:
        env.close()


@pytest.mark.parametrize("env_id", [i for i in ENV_IDS if i != GRASP_ID])
def test_one_step_envs_refuse_a_step_after_the_end(env_id):
    env = _make(env_id)
    try:
        env.reset(seed=0)
        action = env.action_space.sample()
        *_, terminated, _, _ = env.step(action)
        assert terminated
        for _ in range(2):
            with pytest.raises(RuntimeError, match=r"episode ended.*call reset\(\)"):
                env.step(action)
        env.reset(seed=1)
        env.step(action)  # a new episode, a new step
    finally:
        env.close()


def test_time_limit_wrapper_ends_a_grasp_where_the_env_does():
    # A hand that holds still never succeeds or fails early: the episode runs to the cap. Through gym.make the
    # TimeLimit wrapper must end it on the env's own last step, with the env's verdict (a failure reason), and
    # every step equal to the bare env's.
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    hold = np.zeros(4, dtype=np.float32)
    kwargs = dict(hand="ssg", scoop="OS", object="cracker_box", wall_angle=0.4)
    wrapped, bare = _make(GRASP_ID, **kwargs), ScoopGraspEnv(**kwargs)
    try:
        records = [_episode(env, lambda obs: hold, seed=2, max_steps=1000) for env in (wrapped, bare)]
    finally:
        wrapped.close()
        bare.close()
    _assert_identical(records[0], records[1])
    last = records[0][-1]
    assert len(records[0]) - 1 == bare.max_episode_steps == wrapped.spec.max_episode_steps
    assert last[3] and not last[2] and last[-1]["failure_reason"]


@pytest.mark.parametrize(("env_id", "engine"), ENGINE_CASES)
def test_double_close_is_safe(env_id, engine):
    env = _make(env_id, engine=engine)
    env.reset(seed=0)
    env.close()
    env.close()


@pytest.mark.parametrize(("env_id", "engine"), ENGINE_CASES)
def test_pickle_round_trip(env_id, engine):
    env = _make(env_id, engine=engine)
    try:
        env.reset(seed=0)
        copy = pickle.loads(pickle.dumps(env))
    finally:
        env.close()
    try:
        obs, _ = copy.reset(seed=1)
        assert copy.observation_space.contains(obs)
        for _ in range(3):
            obs, reward, terminated, truncated, info = copy.step(copy.action_space.sample())
            assert copy.observation_space.contains(obs)
            assert isinstance(info, dict)
            if terminated or truncated:
                obs, _ = copy.reset()
    finally:
        copy.close()


# -- ScoopGrasp-v0 --------------------------------------------------------------------------------------
def test_scripted_controller_drives_the_phases():
    env = _make(GRASP_ID, hand="ssg", scoop="OS", object="cracker_box", wall_angle=0.4)
    try:
        record = _episode(env, ScoopGraspController(env.unwrapped.control_dt), seed=0)
    finally:
        env.close()
    phases = [step[-1]["phase"] for step in record]
    assert phases[0] == "approach"
    assert len(set(phases)) >= 2, f"stuck in {phases[0]}"
    last = record[-1]
    assert last[2] or last[3]
    assert last[-1]["is_success"] or last[-1]["failure_reason"]


def test_reset_options_swap_the_scoop():
    env = _make(GRASP_ID, hand="ssg", scoop="OS", object="cracker_box", wall_angle=0.0)
    try:
        obs, _ = env.reset(seed=0)
        length_os = Signals.from_array(obs).scoop_length
        obs, _ = env.reset(seed=0, options={"scoop": "1A"})
        length_1a = Signals.from_array(obs).scoop_length
        obs, _ = env.reset(seed=0)  # the new scoop stays for later episodes
        assert Signals.from_array(obs).scoop_length == pytest.approx(length_1a)
        obs, _ = env.reset(seed=0, options={"scoop": None})
        length_none = Signals.from_array(obs).scoop_length
    finally:
        env.close()
    assert length_os == pytest.approx(scoop_gym.CATALOGS["ssg"]["OS"].length, abs=1e-6)
    assert length_1a == pytest.approx(scoop_gym.CATALOGS["ssg"]["1A"].length, abs=1e-6)
    assert length_1a != pytest.approx(length_os)
    assert length_none == 0.0


@pytest.mark.parametrize("engine", ENGINES)
def test_rgb_array_render(engine):
    from scoop_gym.objects import get_object
    from scoop_gym.objects.body import object_rgba

    env = _make(GRASP_ID, render_mode="rgb_array", object="cracker_box", engine=engine)
    try:
        env.reset(seed=0)
        frame = env.render()
    finally:
        env.close()
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    # The side view shows the object: some pixels have its colour's hue (brightness aside).
    rgb = np.asarray(object_rgba(get_object("cracker_box"))[:3])
    direction = frame.reshape(-1, 3) / np.maximum(np.linalg.norm(frame.reshape(-1, 3), axis=1, keepdims=True), 1)
    assert (direction @ (rgb / np.linalg.norm(rgb)) > 0.995).mean() > 0.01, "the object is not in view"


_OUT_OF_RANGE_SCOOP = {"dx": 0.05, "dy": 0.0, "length": 0.5, "width": 0.07, "gamma_s": 0.0}


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"hand": "gripper3000"}, "hand"),
        ({"hand": "ssg", "scoop": "9Z"}, "scoop"),
        ({"hand": "softhand", "scoop": "1A"}, "scoop"),  # an SSG scoop on the SoftHand
        ({"scoop": _OUT_OF_RANGE_SCOOP}, "length"),
        ({"object": "no_such_object"}, "object"),
        ({"render_mode": "hologram"}, "render_mode"),
        ({"gap": -0.01}, "gap"),
    ],
    ids=["hand", "scoop", "scoop-other-hand", "scoop-range", "object", "render_mode", "gap"],
)
def test_bad_constructor_arguments(kwargs, field):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gym.make warns about an undeclared render_mode first
        with pytest.raises(ValueError, match=field):
            _make(GRASP_ID, **kwargs)


@pytest.mark.parametrize(
    ("action", "what"),
    [
        (np.array([0.0, np.nan, 0.0, 0.0], dtype=np.float32), "finite"),
        (np.array([np.inf, 0.0, 0.0, 0.0], dtype=np.float32), "finite"),
        (np.zeros(3, dtype=np.float32), "shape"),
        (np.zeros((2, 4), dtype=np.float32), "shape"),
    ],
    ids=["nan", "inf", "short", "2d"],
)
def test_bad_actions(action, what):
    env = _make(GRASP_ID)
    try:
        env.reset(seed=0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the passive checker may warn before the env raises
            with pytest.raises(ValueError, match=f"action.*{what}"):
                env.step(action)
        # the env is still usable after a refused action
        env.step(np.zeros(4, dtype=np.float32))
    finally:
        env.close()


def test_bad_reset_options():
    env = _make(GRASP_ID)
    try:
        with pytest.raises(ValueError, match="gap"):
            env.reset(seed=0, options={"gap": -1.0})
        with pytest.raises(ValueError, match="scoop"):
            env.reset(seed=0, options={"scoop": "9Z"})
        with pytest.raises(ValueError, match="option"):
            env.reset(seed=0, options={"colour": "red"})
    finally:
        env.close()
