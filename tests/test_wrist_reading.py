"""The wrist F/T reading: the external wrench of all the hand's contacts (normal and friction), on both engines, and
what the env puts in its observation."""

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


def test_the_contact_point_sum_equals_the_vectorized_sum_of_contact_wrenches(pressing_env):
    robot = pressing_env.hand
    contacts = robot.contacts()
    assert len(contacts) >= 2, "the hand should be pressing on something"
    origin = robot.position()
    reading = robot.contact_point_wrench(contacts, origin)
    assert reading.tolist() == _reference_wrench(contacts, origin).tolist()
    assert robot.contact_point_wrench().tolist() == reading.tolist()  # querying for itself gives the same
    assert robot.wrench().tolist() == robot.wrench(contacts, origin).tolist()


def _carried_readings(engine: str, hand: str, scoop: str, obj: str):
    """The reference grasp (no randomization, wall angle 0, seed 0): the F/T force while the object is carried
    clear of the table (5 cm up, no table contact), N (world), and the object's weight, N."""
    from scoop_gym.control.scripted import ScoopGraspController

    env = ScoopGraspEnv(hand=hand, scoop=scoop, object=obj, wall_angle=0.0, randomize=False, engine=engine)
    try:
        obs, _ = env.reset(seed=0)
        controller = ScoopGraspController(env.control_dt)
        start_z = env.world.object_pose()[0][2]
        forces = []
        while True:
            obs, _, terminated, truncated, info = env.step(controller(obs))
            carried = env.world.object_pose()[0][2] - start_z > 0.05 and info["contact_forces"]["object_table"] == 0
            if info["phase"] == "lift" and carried:
                forces.append(env._contacts.wrench[:3].copy())
            if terminated or truncated:
                break
        return np.array(forces), env.layout.object_mass * 9.81
    finally:
        env.close()


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
@pytest.mark.parametrize(("hand", "scoop", "obj"), [("ssg", "OS", "tea_box"), ("softhand", "2C", "tea_box")])
def test_carrying_an_object_reads_its_weight(engine, hand, scoop, obj):
    """Held up by the fingers' friction, the object weighs on the hand: the vertical reading is −weight (10 %),
    the horizontal one near zero, on both engines (PyBullet's contact points alone miss that friction)."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    forces, weight = _carried_readings(engine, hand, scoop, obj)
    assert len(forces) >= 5, "the reference grasp should carry the object"
    mean = forces.mean(axis=0)
    assert mean[2] == pytest.approx(-weight, rel=0.10)
    assert np.hypot(mean[0], mean[1]) < 0.1 * weight


def test_sliding_down_the_wall_reads_the_walls_normal_force_and_friction():
    """In the slide only the scoop plate touches the wall, a contact whose friction PyBullet reports (the plate has
    no rolling friction): the reading from the hand's balance has the contact points' normal force (the wall pushes
    the hand back, −x_W) and their friction's magnitude, and that friction resists the slide (+z) within the cone.
    (The reported friction directions are not a reliable sign: here they point down, with the hand moving down.)"""
    from scoop_gym.control.scripted import ScoopGraspController

    env = ScoopGraspEnv(hand="ssg", scoop="OS", object="tea_box", wall_angle=0.0, randomize=False)
    try:
        obs, _ = env.reset(seed=0)
        controller = ScoopGraspController(env.control_dt)
        wall = env.world.bodies["wall"]
        mu = env.hand.spec.scoop_friction * 0.3  # the plate's multiplier times the wall's (scene.WALL_FRICTION)
        compared = 0
        for _ in range(200):
            obs, _, terminated, truncated, info = env.step(controller(obs))
            if terminated or truncated:
                break
            contacts = env.hand.contacts()
            normal = info["contact_forces"]["hand_wall"]
            if info["phase"] != "slide" or not contacts or any(c[2] != wall for c in contacts) or normal < 1.0:
                continue
            R = env.layout.wall_rotation
            reading = R.T @ env._contacts.wrench[:3]
            points = R.T @ env.hand.contact_point_wrench(contacts, env.hand.position())[:3]
            assert reading[0] == pytest.approx(-normal, rel=0.1) and points[0] == pytest.approx(-normal, rel=0.01)
            assert np.hypot(*reading[1:]) == pytest.approx(np.hypot(*points[1:]), abs=0.1 * normal)
            assert 0.0 < reading[2] <= 1.05 * mu * normal  # friction holds the hand up, at most μ·N
            compared += 1
        assert compared >= 3, "the slide should have steps with only the plate on the wall"
    finally:
        env.close()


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
