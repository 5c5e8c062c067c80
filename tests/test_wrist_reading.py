"""The wrist F/T reading: the external wrench of the hand's contacts, and what the env puts in its observation."""

from __future__ import annotations

import numpy as np
import pytest

from scoop_gym.control.action import encode_action
from scoop_gym.control.signals import Signals
from scoop_gym.envs.scoop_grasp import ScoopGraspEnv


def _reference_wrench(contacts, origin) -> np.ndarray:
    """Σ F and Σ r × F over the contacts, vectorized (normal plus both friction directions, as PyBullet gives them)."""
    c = np.array([(*p[5], *p[7], p[9], *p[11], p[10], *p[13], p[12]) for p in contacts])
    forces = c[:, 3:6] * c[:, 6:7] + c[:, 7:10] * c[:, 10:11] + c[:, 11:14] * c[:, 14:15]
    torques = np.cross(c[:, 0:3] - np.asarray(origin), forces)
    return np.concatenate([forces.sum(axis=0), torques.sum(axis=0)])


@pytest.fixture(params=[("ssg", "OS"), ("softhand", "2B")], ids=["ssg", "softhand"])
def pressing_env(request):
    """A hand pushed down onto the object for a while: many contacts, a clear upward push."""
    hand, scoop = request.param
    env = ScoopGraspEnv(hand=hand, scoop=scoop, object="tea_box", wall_angle=0.3, randomize=False,
                        max_episode_steps=200)
    env.reset(seed=0)
    down = encode_action([0.0, 0.0, -0.05], 0.0)
    for _ in range(25):
        env.step(down)
    yield env
    env.close()


def test_reading_equals_the_vectorized_sum_of_contact_wrenches(pressing_env):
    robot = pressing_env.hand
    contacts = robot.contacts()
    assert len(contacts) >= 2, "the hand should be pressing on something"
    origin = robot.position()
    reading = robot.wrench(contacts, origin)
    # Bit for bit: the observation (and so every rollout) depends on this reading.
    assert reading.tolist() == _reference_wrench(contacts, origin).tolist()
    assert robot.wrench().tolist() == reading.tolist()  # querying for itself gives the same


def test_pressing_down_reads_an_upward_force_in_the_observation(pressing_env):
    env = pressing_env
    obs, *_ = env.step(encode_action([0.0, 0.0, -0.05], 0.0))
    s = Signals.from_array(obs)
    # What pushes back from below is (at least) the wrist's downward drive: N, {W}, z up.
    assert s.force[2] > 1.0
    wrench = env.hand.wrench(env.hand.contacts(), env.hand.position())
    R = env.layout.wall_rotation
    np.testing.assert_array_equal(s.force, (R.T @ wrench[:3]).astype(np.float32))
    np.testing.assert_array_equal(s.torque, (R.T @ wrench[3:]).astype(np.float32))


def test_no_contact_reads_zero():
    env = ScoopGraspEnv(hand="ssg", scoop="OS", object="tea_box", wall_angle=0.0, randomize=False)
    obs, _ = env.reset(seed=0)  # the hand hangs 1.5 cm above the object, 2 cm from the wall
    assert env.hand.contacts() == ()
    assert env.hand.wrench().tolist() == [0.0] * 6
    s = Signals.from_array(obs)
    assert s.force.tolist() == [0.0] * 3 and s.torque.tolist() == [0.0] * 3
    env.close()


def test_every_observation_field_is_where_the_layout_says(pressing_env):
    # The env writes the state vector itself; Signals.from_array reads it by STATE_LAYOUT: both must agree.
    env = pressing_env
    obs, *_ = env.step(encode_action([0.0, 0.0, -0.05], 0.0))
    s = Signals.from_array(obs)
    robot, layout = env.hand, env.layout
    R = layout.wall_rotation

    def f32(x):
        return np.asarray(x, dtype=np.float32)

    assert s.phase == env.task.state.phase
    np.testing.assert_array_equal(f32(s.hand_position), f32(layout.to_wall(robot.position())))
    np.testing.assert_array_equal(f32(s.hand_velocity), f32(R.T @ robot.velocity()))
    assert f32(s.closure_command) == f32(robot.sigma)
    assert f32(s.closure) == f32(robot.closure()) and f32(s.hinge) == f32(robot.hinge_angle())
    np.testing.assert_array_equal(f32(s.object_size), f32([layout.object_height, layout.object_depth]))
    assert f32(s.scoop_length) == f32(env.scoop.length)
    assert f32(s.time) == f32(26 * env.control_dt)  # the fixture's 25 steps and this one
