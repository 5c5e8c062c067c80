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
    """The reference grasp's F/T wrench while it carries the object (``scripts/wrist_reading.py``, which prints it):
    the mean wrench (force N, torque N·m about {H}, world), the object's weight (N) and the steps averaged."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "scripts" / "wrist_reading.py"
    spec = importlib.util.spec_from_file_location("wrist_reading", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.carried_wrench(engine, hand, scoop, obj)


@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
@pytest.mark.parametrize(("hand", "scoop", "obj"), [("ssg", "OS", "tea_box"), ("softhand", "2C", "tea_box")])
def test_carrying_an_object_reads_its_weight(engine, hand, scoop, obj):
    """Held up by the fingers' friction, the object weighs on the hand: the vertical reading is −weight (10 %),
    the horizontal one near zero, on both engines (PyBullet's contact points alone miss that friction)."""
    if engine == "mujoco":
        pytest.importorskip("mujoco")
    wrench, weight, steps = _carried_readings(engine, hand, scoop, obj)
    assert steps >= 5, "the reference grasp should carry the object"
    mean = wrench[:3]
    assert mean[2] == pytest.approx(-weight, rel=0.10)
    assert np.hypot(mean[0], mean[1]) < 0.1 * weight


@pytest.mark.parametrize(("hand", "scoop", "obj"), [("ssg", "OS", "tea_box"), ("softhand", "2C", "tea_box")])
def test_carrying_reads_the_same_torque_on_both_engines(hand, scoop, obj):
    """The torque of the carried weight about {H}: PyBullet's balance (whose constraint torque PyBullet reports with
    the opposite sign of its force) agrees with MuJoCo's own contact sum to 20 mN·m per axis; the sign the other way
    round would read 0.17 N·m on the SoftHand."""
    pytest.importorskip("mujoco")
    torques = [_carried_readings(engine, hand, scoop, obj)[0][3:] for engine in ("pybullet", "mujoco")]
    np.testing.assert_allclose(torques[0], torques[1], atol=0.02)


def test_pybullet_reports_no_friction_for_a_pair_with_rolling_friction():
    """Why the reading is the hand's balance: a tea box pushed sideways on the table by 0.3 N stays put, yet the
    contact points report no friction while the box has rolling and spinning friction, and the 0.3 N without them
    (docs/modelling.md)."""
    from scoop_gym.objects import get_object
    from scoop_gym.scene.scene import Randomization, draw_layout
    from scoop_gym.sim.bullet import BulletWorld
    from scoop_gym.sim.bullet.client import pybullet

    def friction(**dynamics) -> float:
        world = BulletWorld()
        try:
            obj = get_object("tea_box")
            world.add_scene(obj, draw_layout(obj, 0.0, 0.05, np.random.default_rng(0), Randomization.none()))
            pb, body = world.client, world.bodies["object"]
            pb.changeDynamics(body, -1, **dynamics)
            for _ in range(400):
                pb.applyExternalForce(body, -1, [0.3, 0.0, 0.0], pb.getBasePositionAndOrientation(body)[0],
                                      pybullet.WORLD_FRAME)
                world.step()
            assert np.linalg.norm(pb.getBaseVelocity(body)[0]) < 1e-3  # held by static friction
            return float(sum(np.dot(np.array(c[11]) * c[10] + np.array(c[13]) * c[12], [1.0, 0.0, 0.0])
                             for c in pb.getContactPoints(body)))
        finally:
            world.close()

    assert abs(friction()) < 0.01
    assert friction(rollingFriction=0.0, spinningFriction=0.0) == pytest.approx(-0.3, abs=0.01)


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
