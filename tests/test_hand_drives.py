"""The finger drives: a tendon motor of finite speed and elastic, damped joints (docs/modelling.md).

Each hand hangs in free space in a top-grasp orientation (z_H down), its wrist held by the constraint.
"""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest

from scoop_gym.hands import get_hand
from scoop_gym.sim.bullet import BulletHand, BulletWorld

TOP_GRASP = pybullet.getQuaternionFromEuler([math.pi, 0.0, 0.0])  # z_H pointing down


def _robot(hand: str) -> tuple[BulletWorld, BulletHand]:
    sim = BulletWorld()
    return sim, BulletHand(sim, get_hand(hand), None, [0.0, 0.0, 0.5], TOP_GRASP)


def _angles(robot: BulletHand) -> np.ndarray:
    return np.array([s[0] for s in robot.world.client.getJointStates(robot.id, robot.body.finger_joints)])


def _step(robot: BulletHand, seconds: float, before_step=None) -> None:
    for _ in range(round(seconds / robot.world.settings.time_step)):
        robot.drive_step()
        if before_step is not None:
            before_step()
        robot.world.client.stepSimulation()


@pytest.mark.parametrize("hand", ["ssg", "softhand"])
def test_the_tendon_closes_in_closure_time_and_free_joints_reach_their_reference(hand):
    sim, robot = _robot(hand)
    try:
        dt, closure_time = sim.settings.time_step, robot.spec.closure_time
        robot.set_closure(1.0)
        _step(robot, closure_time / 2)
        assert robot.tendon == pytest.approx(0.5, abs=dt / closure_time)  # half-way after half the time
        _step(robot, closure_time / 2 + 0.5)
        assert robot.tendon == 1.0
        specs = [j for f in robot.spec.fingers for j in f.joints]
        reference = np.clip(robot.body.closed_angles, [j.lower for j in specs], [j.upper for j in specs])
        # Free in the air, every joint comes to rest at its reference (within the sag of its spring under gravity).
        np.testing.assert_allclose(_angles(robot), reference, atol=0.05)
    finally:
        sim.close()


def test_an_open_ssg_finger_yields_to_gravity_like_its_springs():
    """Held sideways (fingers horizontal), each open finger sags until its proximal spring carries the weight of
    the phalanges: a mean deflection of the gravity torque about that joint over its stiffness.

    The joints' damping is one-sided (physics version 4, docs/modelling.md): the finger still rings about
    its mean, about ±0.014 rad, where version 3's drive rang ±0.022 rad at 9 Hz; the test averages two seconds.
    """
    sim = BulletWorld()
    pb = sim.client
    try:
        sideways = pybullet.getQuaternionFromEuler([0.0, math.pi / 2, 0.0])  # z_H, along the fingers, horizontal
        pb.setGravity(0.0, 0.0, 0.0)
        robot = BulletHand(sim, get_hand("ssg"), None, [0.0, 0.0, 0.5], sideways)
        _step(robot, 0.5)
        np.testing.assert_allclose(_angles(robot), 0.0, atol=1e-6)  # no load, no deflection
        pb.setGravity(0.0, 0.0, -9.81)
        _step(robot, 2.0)
        first = robot.body.finger_joints[0]
        samples = []
        _step(robot, 2.0, lambda: samples.append(pb.getJointState(robot.id, first)[0]))
        joint = pb.getJointInfo(robot.id, first)
        frame = pb.getLinkState(robot.id, first)
        pivot = np.array(frame[4])  # the link frame's origin lies on the joint axis
        axis = np.array(pybullet.getMatrixFromQuaternion(frame[5])).reshape(3, 3) @ np.array(joint[13])
        # In static equilibrium the proximal spring carries the weight of every phalanx distal to it.
        torque = 0.0
        for link in robot.body.finger_joints[:3]:
            com = np.array(pb.getLinkState(robot.id, link)[0])
            weight = np.array([0.0, 0.0, -9.81 * pb.getDynamicsInfo(robot.id, link)[0]])
            torque += float(np.cross(com - pivot, weight) @ axis)
        deflection = float(np.mean(samples))
        assert np.ptp(samples) < 0.035  # rad: version 3's drive rang 0.044 peak to peak
        assert abs(deflection) > 0.01  # it sags, and by what its spring gives
        assert deflection == pytest.approx(torque / robot.body.stiffness[0], rel=0.1)
    finally:
        sim.close()
