"""A hand on a floating wrist: the arm is not simulated, a constraint drives the palm.

The wrist constraint pulls the hand base {H} toward a target pose with at most
``WRIST_MAX_FORCE``, as a stiff position-controlled arm would. The wrist's 6-axis
force–torque reading is the external wrench the world applies to the hand through its
contacts (normal and friction forces, torques about {H}'s origin): what a gravity-
compensated F/T sensor reads in quasi-static motion. The constraint's own reaction is not
used: on the 19-joint SoftHand it carries solver noise of tens of newtons.
"""

from __future__ import annotations

import functools

import numpy as np
import pybullet

from scoop_gym.design.scoop import ScoopDesign
from scoop_gym.hands.base import HandBody, HandSpec, build_hand, gain_for, set_closure
from scoop_gym.sim.bullet import Sim

WRIST_ERP = 0.2  # error reduction per 240 Hz step of the wrist constraint (PyBullet's default)
WRIST_MAX_FORCE = 60.0  # N; a light arm (UR5/iiwa class) pushes harder, a hand needs no more


class Robot:
    """One hand with its scoop, mounted on a floating wrist, in one world.

    Args:
        sim: the world.
        spec: the hand.
        scoop: the scoop, or None.
        position: initial {H} origin, m (world).
        orientation: initial {H} orientation, quaternion xyzw (world).
        name: body name in ``sim``.
    """

    def __init__(self, sim: Sim, spec: HandSpec, scoop: ScoopDesign | None, position, orientation,
                 name: str = "hand"):
        self.sim = sim
        self.spec = spec
        self.scoop = scoop
        pb = sim.client
        time_step = sim.settings.time_step
        self.body: HandBody = build_hand(pb, spec, scoop, position, orientation, time_step)
        # The constraint's error reduction also acts per step: same per-second pull at any step.
        self._erp = gain_for(WRIST_ERP, time_step)
        self.id = sim.add(name, self.body.body)
        self.orientation = tuple(orientation)
        self.target = np.asarray(position, dtype=float)
        self.constraint = pb.createConstraint(self.id, -1, -1, -1, pybullet.JOINT_FIXED, [0, 0, 0], [0, 0, 0],
                                              list(position), childFrameOrientation=list(orientation))
        pb.changeConstraint(self.constraint, list(position), list(orientation), maxForce=WRIST_MAX_FORCE,
                            erp=self._erp)
        # Bound once: called every physics step (BulletClient builds a partial on each attribute access).
        self._change_constraint = functools.partial(pybullet.changeConstraint, self.constraint,
                                                    physicsClientId=pb._client)
        self.sigma = 0.0

    # -- commands --------------------------------------------------------------------------------
    def set_wrist_target(self, position) -> None:
        """Move the wrist target to ``position`` (m, world); the orientation stays fixed."""
        self.target = np.asarray(position, dtype=float)
        self._change_constraint(self.target.tolist(), self.orientation, maxForce=WRIST_MAX_FORCE, erp=self._erp)

    def glide_wrist(self, end, substeps: int, step) -> None:
        """Move the wrist target to ``end`` in ``substeps`` equal increments, calling ``step()``
        (one physics step) after each: a target that jumps once per control step would make the
        hand accelerate in pulses that the F/T sensor reads as contacts."""
        start = self.target
        delta = np.asarray(end, dtype=float) - start
        change, orn, erp = self._change_constraint, self.orientation, self._erp
        for k in range(1, substeps + 1):
            target = start + delta * (k / substeps)
            change(target.tolist(), orn, maxForce=WRIST_MAX_FORCE, erp=erp)
            step()
        self.target = target

    def set_closure(self, sigma: float) -> None:
        """Drive the fingers toward closure ``sigma`` ∈ [0, 1]."""
        sigma = float(np.clip(sigma, 0.0, 1.0))
        if sigma != self.sigma:
            self.sigma = sigma
            set_closure(self.sim.client, self.body, self.spec, sigma)

    # -- readings -------------------------------------------------------------------------------
    def wrench(self, contacts=None) -> np.ndarray:
        """External wrench on the hand: force (N) and torque about {H}'s origin (N·m), world axes.

        Args:
            contacts: this step's ``getContactPoints(bodyA=hand)``, if already queried.
        """
        pb = self.sim.client
        if contacts is None:
            contacts = pb.getContactPoints(bodyA=self.id)
        if not contacts:
            return np.zeros(6)
        origin = np.asarray(pb.getBasePositionAndOrientation(self.id)[0])
        # Normal on B points from B to A and pushes the hand away; PyBullet reports the
        # friction directions so that they act on A as given (checked by sliding on the table).
        c = np.array([(*p[5], *p[7], p[9], *p[11], p[10], *p[13], p[12]) for p in contacts])
        forces = c[:, 3:6] * c[:, 6:7] + c[:, 7:10] * c[:, 10:11] + c[:, 11:14] * c[:, 14:15]
        torques = np.cross(c[:, 0:3] - origin, forces)
        return np.concatenate([forces.sum(axis=0), torques.sum(axis=0)])

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """{H} origin (m) and orientation (xyzw) in the world."""
        pos, orn = self.sim.client.getBasePositionAndOrientation(self.id)
        return np.asarray(pos), np.asarray(orn)

    def velocity(self) -> np.ndarray:
        """Linear velocity of {H}, m/s (world)."""
        return np.asarray(self.sim.client.getBaseVelocity(self.id)[0])

    def closure(self) -> float:
        """Measured closure: mean over active joints of angle / closed angle, ≈ σ when free."""
        b = self.body
        active = ~b.passive
        q = np.array([s[0] for s in self.sim.client.getJointStates(b.body, b.finger_joints)])
        return float(np.mean(q[active] / b.closed_angles[active]))

    def hinge_angle(self) -> float:
        """Scoop hinge deflection, rad (≤ 0: the plate yields toward the fingers); 0 without a scoop."""
        if self.body.scoop_joint is None:
            return 0.0
        return float(self.sim.client.getJointState(self.body.body, self.body.scoop_joint)[0])

    def scoop_tip(self) -> np.ndarray | None:
        """World position of the centre of the scoop's free edge (m), or None without a scoop."""
        if self.body.scoop_link is None:
            return None
        state = self.sim.client.getLinkState(self.id, self.body.scoop_link, computeForwardKinematics=True)
        pos, orn = np.asarray(state[4]), state[5]
        R = np.asarray(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return pos + R[:, 2] * self.scoop.length
