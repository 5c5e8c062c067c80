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
from scoop_gym.hands.base import HandBody, HandSpec, build_hand, gain_for, spring_limits
from scoop_gym.hands.wrist import WRIST_ERP, WRIST_MAX_FORCE
from scoop_gym.sim.bullet import Sim
from scoop_gym.sim.world import Hand


class Robot(Hand):
    """One hand with its scoop, mounted on a floating wrist, in one PyBullet world.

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
        # Queries bound once: they run every control step, and BulletClient builds a new partial on
        # each attribute access (about a tenth of the env's own time per step, measured).
        bind = functools.partial(functools.partial, physicsClientId=pb._client)
        self._change_constraint = bind(pybullet.changeConstraint, self.constraint)
        self._base_pose = bind(pybullet.getBasePositionAndOrientation, self.id)
        self._base_velocity = bind(pybullet.getBaseVelocity, self.id)
        self._contacts = bind(pybullet.getContactPoints, self.id)
        active = ~self.body.passive
        self._active_joints = [j for j, a in zip(self.body.finger_joints, active, strict=True) if a]
        self._active_closed = self.body.closed_angles[active]
        # One query reads the active finger joints and, last, the scoop hinge.
        hinge = [] if self.body.scoop_joint is None else [self.body.scoop_joint]
        self._joint_states = bind(pybullet.getJointStates, self.id, self._active_joints + hinge)
        self._finger_states = bind(pybullet.getJointStates, self.id, self.body.finger_joints)
        n = len(self.body.finger_joints)
        self._set_drives = bind(pybullet.setJointMotorControlArray, self.id, self.body.finger_joints,
                                pybullet.POSITION_CONTROL, positionGains=[self.body.finger_gain] * n,
                                velocityGains=[1.0] * n)
        self._closed = self.body.closed_angles.tolist()
        self._springs = self.body.stiffness.tolist()
        self._n_active = len(self._active_joints)
        self.sigma = 0.0  # the commanded closure
        self.tendon = 0.0  # the tendon (synergy) motor's state, which follows the command at finite speed
        self._tendon_rate = time_step / spec.closure_time  # its largest change per physics step

    # -- commands --------------------------------------------------------------------------------
    def set_wrist_target(self, position) -> None:
        """Move the wrist target to ``position`` (m, world); the orientation stays fixed."""
        self.target = np.asarray(position, dtype=float)
        self._change_constraint(self.target.tolist(), self.orientation, maxForce=WRIST_MAX_FORCE, erp=self._erp)

    def glide_wrist(self, end, substeps: int, step) -> None:
        """Move the wrist target to ``end`` in ``substeps`` equal increments, calling ``step()``
        (one physics step) after each: a target that jumps once per control step would make the
        hand accelerate in pulses that the F/T sensor reads as contacts."""
        # Scalar arithmetic: the same IEEE operations as the vector form start + delta * (k / n), less call overhead.
        start = self.target.tolist()
        delta = [e - s for e, s in zip(np.asarray(end, dtype=float).tolist(), start, strict=True)]
        change, orn, erp = self._change_constraint, self.orientation, self._erp
        drive = self.drive_step
        for k in range(1, substeps + 1):
            f = k / substeps
            target = [s + d * f for s, d in zip(start, delta, strict=True)]
            change(target, orn, maxForce=WRIST_MAX_FORCE, erp=erp)
            drive()
            step()
        self.target = np.array(target)

    def set_closure(self, sigma: float) -> None:
        """Command closure ``sigma`` ∈ [0, 1]; the tendon motor moves toward it (:meth:`drive_step`)."""
        self.sigma = min(max(float(sigma), 0.0), 1.0)

    def drive_step(self) -> None:
        """Before one physics step: move the tendon motor toward the command by at most one step of its
        speed (``1 / closure_time`` per second) and set every finger joint's spring torque limit for this
        step (:func:`hands.base.spring_limits`; the damping acts through the motors' gain)."""
        error = self.sigma - self.tendon
        if error != 0.0:
            rate = self._tendon_rate
            self.tendon = self.sigma if abs(error) <= rate else self.tendon + (rate if error > 0 else -rate)
        sigma = self.tendon
        targets = [sigma * c for c in self._closed]
        forces = spring_limits(targets, self._finger_states(), self._springs)
        self._set_drives(targetPositions=targets, forces=forces)

    def hold(self, steps: int, step) -> None:
        """``steps`` physics steps (``step()`` each) with the wrist target and the closure command unchanged,
        the drives set before each, as in :meth:`glide_wrist`."""
        drive = self.drive_step
        for _ in range(steps):
            drive()
            step()

    # -- readings -------------------------------------------------------------------------------
    def wrench(self, contacts=None, origin=None) -> np.ndarray:
        """External wrench on the hand: force (N) and torque about {H}'s origin (N·m), world axes.

        Args:
            contacts: this step's ``getContactPoints(bodyA=hand)``, if already queried.
            origin: this step's {H} origin (m, world), if already queried.
        """
        if contacts is None:
            contacts = self._contacts()
        if not contacts:
            return np.zeros(6)
        if origin is None:
            origin = self._base_pose()[0]
        else:
            origin = np.asarray(origin).tolist()
        # Normal on B points from B to A and pushes the hand away; PyBullet reports the
        # friction directions so that they act on A as given (checked by sliding on the table).
        # Scalar arithmetic, contact by contact: the operations (and the row-by-row sums) numpy
        # did on the stacked contacts, at a third of the cost for the usual 5-20 contacts.
        ox, oy, oz = origin
        sums = None
        for p in contacts:
            (px, py, pz), (nx, ny, nz), fn = p[5], p[7], p[9]
            (ax, ay, az), fa, (bx, by, bz), fb = p[11], p[10], p[13], p[12]
            fx = nx * fn + ax * fa + bx * fb
            fy = ny * fn + ay * fa + by * fb
            fz = nz * fn + az * fa + bz * fb
            rx, ry, rz = px - ox, py - oy, pz - oz
            tx, ty, tz = ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx
            if sums is None:  # numpy's sum starts from the first row, too (the sign of a zero survives)
                sums = [fx, fy, fz, tx, ty, tz]
            else:
                sums[0] += fx
                sums[1] += fy
                sums[2] += fz
                sums[3] += tx
                sums[4] += ty
                sums[5] += tz
        return np.array(sums)

    def pose(self) -> tuple[np.ndarray, np.ndarray]:
        """{H} origin (m) and orientation (xyzw) in the world."""
        pos, orn = self._base_pose()
        return np.asarray(pos), np.asarray(orn)

    def position(self) -> np.ndarray:
        """{H} origin, m (world)."""
        return np.array(self._base_pose()[0])

    def velocity(self) -> np.ndarray:
        """Linear velocity of {H}, m/s (world)."""
        return np.array(self._base_velocity()[0])

    def contacts(self) -> tuple:
        """This step's contact points of the hand (``getContactPoints(bodyA=hand)`` tuples)."""
        return self._contacts()

    def closure_and_hinge(self) -> tuple[float, float]:
        """:meth:`closure` and :meth:`hinge_angle` from one joint query."""
        states = self._joint_states()
        n = self._n_active
        ratios = np.array([s[0] for s in states[:n]]) / self._active_closed
        # numpy.mean's own sum and division, without its wrapper.
        closure = float(np.add.reduce(ratios) / n)
        return closure, (float(states[n][0]) if len(states) > n else 0.0)

    def closure(self) -> float:
        """Measured closure: mean over active joints of angle / closed angle, ≈ σ when free."""
        return self.closure_and_hinge()[0]

    def hinge_angle(self) -> float:
        """Scoop hinge deflection, rad (≤ 0: the plate yields toward the fingers); 0 without a scoop."""
        return self.closure_and_hinge()[1]

    def scoop_tip(self) -> np.ndarray | None:
        """World position of the centre of the scoop's free edge (m), or None without a scoop."""
        if self.body.scoop_link is None:
            return None
        state = self.sim.client.getLinkState(self.id, self.body.scoop_link, computeForwardKinematics=True)
        pos, orn = np.asarray(state[4]), state[5]
        R = np.asarray(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return pos + R[:, 2] * self.scoop.length
