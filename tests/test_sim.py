"""The sim wrapper alone: its own client, named bodies, snapshots, a full reset, a safe close."""

from __future__ import annotations

import dataclasses

import numpy as np
import pybullet
import pytest

from scoop_gym.sim.bullet import BulletWorld
from scoop_gym.sim.settings import PHYSICS_V1, SolverSettings


def _ball(sim: BulletWorld, name: str, z: float) -> int:
    pb = sim.client
    body = pb.createMultiBody(0.1, pb.createCollisionShape(pybullet.GEOM_SPHERE, radius=0.02), -1, [0, 0, z])
    return sim.add(name, body)


def test_bodies_are_named_and_unique():
    sim = BulletWorld()
    _ball(sim, "ball", 1.0)
    with pytest.raises(ValueError, match="already exists"):
        sim.add("ball", 0)
    assert sim.body("ball") == sim.bodies["ball"]
    sim.remove("ball")
    assert "ball" not in sim.bodies
    sim.close()


def test_two_worlds_do_not_share_state():
    a, b = BulletWorld(), BulletWorld()
    _ball(a, "ball", 1.0)
    assert b.client.getNumBodies() == 0 and a.client.getNumBodies() == 1
    a.close()
    b.close()


def test_restore_state_brings_back_the_snapshot():
    sim = BulletWorld()
    _ball(sim, "ball", 1.0)
    state = sim.save_state()
    sim.step(60)
    fallen = sim.get_base_pose("ball")[0][2]
    sim.restore_state(state)
    assert sim.get_base_pose("ball")[0][2] == pytest.approx(1.0)
    assert fallen < 1.0
    assert np.allclose(sim.get_base_velocity("ball")[0], 0.0)
    sim.remove_state(state)
    sim.close()


def test_reset_world_is_a_full_reset_and_keeps_settings():
    sim = BulletWorld(settings=SolverSettings(time_step=1 / 480, solver_iterations=7, substeps=12))
    _ball(sim, "ball", 1.0)
    sim.reset_world()
    assert sim.bodies == {} and sim.client.getNumBodies() == 0
    params = sim.client.getPhysicsEngineParameters()
    assert params["fixedTimeStep"] == pytest.approx(1 / 480) and params["numSolverIterations"] == 7
    assert sim.settings.control_dt == pytest.approx(12 / 480)
    sim.close()


def test_refined_settings_keep_the_control_rate():
    s = SolverSettings()
    r = s.refined(4)
    assert r.time_step == pytest.approx(s.time_step / 4) and r.control_dt == pytest.approx(s.control_dt)
    assert r.solver_iterations == s.solver_iterations
    assert r.cone_friction == s.cone_friction and PHYSICS_V1.refined(4).cone_friction


def _scripted_observations(solver: SolverSettings) -> np.ndarray:
    from scoop_gym.control.scripted import ScoopGraspController
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    env = ScoopGraspEnv(hand="ssg", scoop="OS", object="tea_box", wall_angle=0.4, solver=solver)
    try:
        obs, _ = env.reset(seed=0)
        controller, seen = ScoopGraspController(env.control_dt), [obs]
        while True:
            obs, _, terminated, truncated, _ = env.step(controller(obs))
            seen.append(obs)
            if terminated or truncated:
                return np.array(seen)
    finally:
        env.close()


def test_the_friction_model_reaches_the_engine():
    # Same step, same seed, only the friction model differs: a grasp's contacts must feel it (on any machine;
    # the fingerprint tests check the exact rollouts only where they were recorded).
    cone = _scripted_observations(PHYSICS_V1)
    pyramid = _scripted_observations(dataclasses.replace(PHYSICS_V1, cone_friction=False))
    assert cone.shape != pyramid.shape or not np.array_equal(cone, pyramid)
    assert np.array_equal(cone, _scripted_observations(PHYSICS_V1))  # and the difference is not noise


def test_close_twice_is_safe_and_use_after_close_raises():
    sim = BulletWorld()
    sim.close()
    sim.close()
    with pytest.raises(RuntimeError, match="closed"):
        sim.client.getNumBodies()
