"""The hand in a PyBullet world: one multibody whose base frame is {H}, on a floating wrist.

The arm is not simulated: a fixed constraint pulls the hand base {H} toward the wrist target with at most
``WRIST_MAX_FORCE``, as a stiff position-controlled arm would. The wrist's 6-axis force–torque reading is the
external wrench the world applies to the hand through its contacts (normal and friction forces, torques about
{H}'s origin): what a gravity-compensated F/T sensor reads in quasi-static motion. The constraint's own
reaction is not used: on the 19-joint SoftHand it carries solver noise of tens of newtons.

The finger springs (``hands/base.py``'s model) act through PyBullet's implicit position motors: each joint's
motor pulls toward σ·q_closed with its spring's torque at the current angle as the force limit, damped through
its gain (:func:`spring_limits`, ``hands.base.finger_gain_for``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from scoop_gym.design.scoop import ScoopDesign
from scoop_gym.hands.base import REFERENCE_STEP, SCOOP_COLOR, HandSpec, box_inertia, finger_gain_for, gain_for
from scoop_gym.hands.wrist import WRIST_ERP, WRIST_MAX_FORCE
from scoop_gym.sim.bullet.client import BulletClient, pybullet
from scoop_gym.sim.settings import GRAVITY
from scoop_gym.sim.transforms import matrix_from_quaternion
from scoop_gym.sim.world import Hand


@dataclass
class HandBody:
    """A hand instantiated in a PyBullet world.

    Attributes:
        body: PyBullet body id.
        finger_joints: joint indices of the finger joints, in spec order.
        scoop_joint: joint index of the scoop hinge, or None without a scoop.
        scoop_link: link index of the scoop plate, or None.
        closed_angles: reference angle of each finger joint at σ = 1, rad.
        passive: mask of passive (abduction) joints.
        max_torques: drive torque of each finger joint at rest under full tension, N·m.
        stiffness: spring stiffness of each finger joint, N·m/rad.
        mass: total mass, kg.
        hinge_gain: per-step position gain of the scoop hinge's motor at this world's time step.
        finger_gain: per-step position gain of the finger joints' motors, ``dt / t_d``: their
            motors drive toward the joint velocity at which spring and damper balance.
    """

    body: int
    finger_joints: list[int]
    scoop_joint: int | None
    scoop_link: int | None
    closed_angles: np.ndarray
    passive: np.ndarray
    max_torques: np.ndarray
    stiffness: np.ndarray
    mass: float
    hinge_gain: float
    finger_gain: float


def _capsule(pb, radius, length, color):
    """A phalanx: a capsule of ``radius`` (m) on the segment from its joint to ``length`` (m) along the link's
    z axis (hands/kinematics.py, the evaluator's shape too)."""
    offset = [0.0, 0.0, length / 2]
    col = pb.createCollisionShape(pybullet.GEOM_CAPSULE, radius=radius, height=length, collisionFramePosition=offset)
    vis = pb.createVisualShape(pybullet.GEOM_CAPSULE, radius=radius, length=length, visualFramePosition=offset,
                               rgbaColor=color)
    return col, vis


def _box(pb, half, offset=(0.0, 0.0, 0.0), color=None):
    col = pb.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half, collisionFramePosition=offset)
    vis = -1
    if color is not None:
        vis = pb.createVisualShape(pybullet.GEOM_BOX, halfExtents=half, visualFramePosition=offset,
                                   rgbaColor=color)
    return col, vis


def build_hand(pb: BulletClient, spec: HandSpec, scoop: ScoopDesign | None, position, orientation,
               time_step: float = REFERENCE_STEP) -> HandBody:
    """Create the hand (and its scoop) as one multibody whose base frame is {H}.

    Args:
        pb: the world's BulletClient.
        spec: the hand.
        scoop: the scoop design, or None for no scoop.
        position: {H} origin in the world, m.
        orientation: {H} orientation in the world, quaternion (x, y, z, w).
        time_step: the world's physics step, s (the drive gains are rescaled to it).

    Returns:
        The built hand; its drives are configured open (σ = 0).
    """
    px, py, pz = spec.palm_size
    palm_col, palm_vis = _box(pb, [px / 2, py / 2, pz / 2], (spec.palm_center_x, 0.0, -pz / 2), spec.color)

    masses, cols, viss, poss, orns, inertial_pos, parents, types, axes = [], [], [], [], [], [], [], [], []
    closed, passive, torques, springs, finger_joints = [], [], [], [], []
    scoop_joint = scoop_link = None

    def add_link(mass, col, vis, pos, orn, com, parent, jtype, axis):
        masses.append(mass)
        cols.append(col)
        viss.append(vis)
        poss.append(pos)
        orns.append(orn)
        inertial_pos.append(com)
        parents.append(parent)
        types.append(jtype)
        axes.append(axis)
        return len(masses) - 1  # link index == joint index

    if scoop is not None:
        t, w, l = scoop.thickness, scoop.width, scoop.length
        col, vis = _box(pb, [t / 2, w / 2, l / 2], (0.0, 0.0, l / 2), SCOOP_COLOR)
        orn = pybullet.getQuaternionFromEuler([0.0, 0.0, scoop.gamma_s])
        # The plate's mid-plane passes through the scoop centre (dx, dy).
        hinge = [scoop.dx, scoop.dy, spec.scoop_mount_z]
        scoop_link = add_link(scoop.mass, col, vis, hinge, orn, [0.0, 0.0, l / 2], 0,
                              pybullet.JOINT_REVOLUTE, [0.0, 1.0, 0.0])
        scoop_joint = scoop_link

    for finger in spec.fingers:
        parent = 0
        pos = list(finger.base)
        orn = pybullet.getQuaternionFromEuler(finger.base_rpy)
        for j in finger.joints:
            if j.length > 0:
                col, vis = _capsule(pb, j.thickness / 2, j.length, spec.color)
            else:
                col, vis = -1, -1
            idx = add_link(j.mass, col, vis, pos, orn, [0.0, 0.0, j.length / 2], parent,
                           pybullet.JOINT_REVOLUTE, list(j.axis))
            finger_joints.append(idx)
            closed.append(0.0 if j.passive else j.closed)
            passive.append(j.passive)
            torques.append(j.max_torque)
            springs.append(j.spring)
            parent = idx + 1  # createMultiBody counts parents from 1 (0 is the base)
            pos = [0.0, 0.0, j.length]
            orn = [0.0, 0.0, 0.0, 1.0]

    body = pb.createMultiBody(
        baseMass=spec.palm_mass,
        baseCollisionShapeIndex=palm_col,
        baseVisualShapeIndex=palm_vis,
        basePosition=list(position),
        baseOrientation=list(orientation),
        # Keep the base's inertial frame at {H}: PyBullet reports and constrains a base at its
        # inertial frame, and the wrist acts at {H}. (The palm's COM is 15 mm off: immaterial
        # for a wrist-held palm.)
        baseInertialFramePosition=[0.0, 0.0, 0.0],
        linkMasses=masses,
        linkCollisionShapeIndices=cols,
        linkVisualShapeIndices=viss,
        linkPositions=poss,
        linkOrientations=orns,
        linkInertialFramePositions=inertial_pos,
        linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]] * len(masses),
        linkParentIndices=parents,
        linkJointTypes=types,
        linkJointAxis=axes,
    )
    # A phalanx's inertia is that of its box (thickness × width × length), as on MuJoCo: PyBullet would derive one
    # from the capsule. The scoop plate's is its box's, derived. Abduction links have no shape: a tiny inertia
    # keeps the solver well conditioned.
    finger_specs = iter([j for f in spec.fingers for j in f.joints])
    for link, col in enumerate(cols):
        if scoop_link is not None and link == scoop_link:
            continue
        j = next(finger_specs)
        inertia = box_inertia(j.mass, (j.thickness, j.width, j.length)) if col != -1 else [2e-6, 2e-6, 2e-6]
        pb.changeDynamics(body, link, localInertiaDiagonal=inertia)
    # Soft pads touch over a patch, not a point (a soft-finger contact). A Hertzian patch of
    # radius a resists twisting with up to (3π/16)·μ·a·N and rolling with loss·a·N; PyBullet
    # combines a pair's lengths as r_hand·μ_object + μ_hand·r_object (objects carry r = 0), so
    # the hand's lengths carry μ_hand and the contact gets μ = μ_hand·μ_object in both.
    a = spec.pad_contact_radius
    soft = {"contactStiffness": spec.pad_stiffness, "contactDamping": spec.pad_damping,
            "spinningFriction": 3.0 * np.pi / 16.0 * a * spec.finger_friction,
            "rollingFriction": spec.pad_loss_factor * a * spec.finger_friction}
    pb.changeDynamics(body, -1, lateralFriction=spec.finger_friction, **soft)
    for idx in finger_joints:
        pb.changeDynamics(body, idx, lateralFriction=spec.finger_friction, jointDamping=0.0, **soft)
    specs = [j for f in spec.fingers for j in f.joints]
    for idx, j in zip(finger_joints, specs, strict=True):
        pb.changeDynamics(body, idx, jointLowerLimit=j.lower, jointUpperLimit=j.upper, jointLimitForce=50.0)
    if scoop_joint is not None:
        # The plate's own flexibility (ABS-M30 "flexible enough to comply with the wall") as a
        # compliant contact: near the hinge the spring gives no compliance.
        pb.changeDynamics(body, scoop_link, lateralFriction=spec.scoop_friction,
                          contactStiffness=spec.plate_stiffness, contactDamping=spec.plate_damping,
                          jointLowerLimit=-spec.hinge_range, jointUpperLimit=2 * spec.hinge_stop)

    total_mass = spec.palm_mass + sum(masses)
    hand = HandBody(body, finger_joints, scoop_joint, scoop_link, np.asarray(closed), np.asarray(passive),
                    np.asarray(torques), np.asarray(springs), total_mass, gain_for(spec.hinge_gain, time_step),
                    finger_gain_for(spec.joint_damping_time, time_step))
    # The scoop hinge: PyBullet's implicit joint motor holds the rest angle up to the yield
    # torque (an explicit spring on a 30 g plate is unstable at 240 Hz, and PyBullet's joint
    # limits are too soft to act as the stop under a squeeze).
    if scoop_joint is not None:
        pb.setJointMotorControl2(body, scoop_joint, pybullet.POSITION_CONTROL, targetPosition=spec.hinge_stop,
                                 force=spec.hinge_yield, positionGain=hand.hinge_gain, velocityGain=1.0)
    set_drives(pb, hand, 0.0)
    return hand


def spring_limits(targets, states, springs) -> list[float]:
    """The finger motors' force limits for one physics step: each joint's spring torque ``k·|target − q|``.

    The motor (gain of :func:`finger_gain_for`) drives the joint toward the velocity
    ``(target − q)/t_d`` at which the spring and a damper c = k·t_d balance, with at most the spring's
    torque. So a joint moving toward its reference is damped (the balance velocity caps it,
    implicitly), one moving away is resisted by its spring alone: a one-sided damper.
    docs/modelling.md ("Joint damping") gives the two-sided forms that were measured and why they
    were not kept. Scalar arithmetic: this runs before every physics step.

    Args:
        targets: each joint's spring reference σ·q_closed, rad.
        states: each joint's ``getJointStates`` row (angle, rad, first).
        springs: each joint's stiffness k, N·m/rad.
    """
    return [k * abs(t - s[0]) for k, t, s in zip(springs, targets, states, strict=True)]


def set_drives(pb: BulletClient, hand: HandBody, sigma: float) -> None:
    """Set the finger drives for tendon state ``sigma`` ∈ [0, 1] (0 open, 1 fully closed).

    Each joint's motor pulls toward ``sigma·closed`` (passive joints toward 0) with its spring's
    torque (:func:`spring_limits`) at the current joint angle, damped through its gain
    (:func:`finger_gain_for`).
    """
    targets = (np.clip(sigma, 0.0, 1.0) * hand.closed_angles).tolist()
    states = pb.getJointStates(hand.body, hand.finger_joints)
    forces = spring_limits(targets, states, hand.stiffness.tolist())
    n = len(hand.finger_joints)
    pb.setJointMotorControlArray(
        hand.body,
        hand.finger_joints,
        pybullet.POSITION_CONTROL,
        targetPositions=targets,
        forces=forces,
        positionGains=[hand.finger_gain] * n,
        velocityGains=[1.0] * n,
    )


def _momenta(positions, orientations, velocities, angular_velocities, masses, inertias, origin):
    """Linear momentum (kg·m/s) and angular momentum about ``origin`` (kg·m²/s) of rigid parts, world: each part's
    centre of mass, inertial-frame orientation (xyzw), velocities, mass and principal inertia, stacked."""
    linear = masses[:, None] * velocities
    angular = np.cross(positions - origin, linear).sum(axis=0)
    for q, inertia, omega in zip(orientations, inertias, angular_velocities, strict=True):
        R = matrix_from_quaternion(q)
        angular = angular + R @ (inertia * (R.T @ omega))
    return linear.sum(axis=0), angular


class BulletHand(Hand):
    """One hand with its scoop, mounted on a floating wrist, in one PyBullet world.

    Args:
        world: the :class:`~scoop_gym.sim.bullet.world.BulletWorld`.
        spec: the hand.
        scoop: the scoop, or None.
        position: initial {H} origin, m (world).
        orientation: initial {H} orientation, quaternion xyzw (world).
        name: body name in ``world``.
    """

    def __init__(self, world, spec: HandSpec, scoop: ScoopDesign | None, position, orientation,
                 name: str = "hand"):
        self.world = world
        pb = world.client
        time_step = world.settings.time_step
        self._start_drives(spec, scoop, position, orientation, time_step)
        self.body: HandBody = build_hand(pb, spec, scoop, position, orientation, time_step)
        # The constraint's error reduction also acts per step: same per-second pull at any step.
        self._erp = gain_for(WRIST_ERP, time_step)
        self.id = world.add(name, self.body.body)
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
        # For the F/T reading's balance (wrench): every part's mass and principal inertia, and the queries.
        links = list(range(pb.getNumJoints(self.id)))
        dynamics = [pb.getDynamicsInfo(self.id, link) for link in [-1, *links]]
        self._masses = np.array([d[0] for d in dynamics])
        self._inertias = np.array([d[2] for d in dynamics])
        self._link_states = bind(pybullet.getLinkStates, self.id, links, computeLinkVelocity=1)
        self._constraint_state = bind(pybullet.getConstraintState, self.constraint)
        self._momentum_before = None

    # -- the hooks of Hand ---------------------------------------------------------------------------
    def _wrist_path(self, end, substeps: int):
        # Scalar arithmetic: the same IEEE operations as the vector form start + delta * (k / n), less call
        # overhead.
        start = self.target.tolist()
        delta = [e - s for e, s in zip(np.asarray(end, dtype=float).tolist(), start, strict=True)]
        return [[s + d * (k / substeps) for s, d in zip(start, delta, strict=True)] for k in range(1, substeps + 1)]

    def _move_wrist(self, command) -> None:
        self._change_constraint(command, self.orientation, maxForce=WRIST_MAX_FORCE, erp=self._erp)

    def _target_of(self, command) -> np.ndarray:
        return np.array(command)

    def _drive_fingers(self, moved: bool) -> None:
        # Every step, moved or not: the springs' torque limits follow the joint angles (spring_limits; the
        # damping acts through the motors' gain).
        sigma = self.tendon
        targets = [sigma * c for c in self._closed]
        forces = spring_limits(targets, self._finger_states(), self._springs)
        self._set_drives(targetPositions=targets, forces=forces)

    def set_wrist_target(self, position) -> None:
        """Move the wrist target to ``position`` (m, world) at once; the orientation stays fixed."""
        self.target = np.asarray(position, dtype=float)
        self._move_wrist(self.target.tolist())

    # -- readings -------------------------------------------------------------------------------
    def contact_point_wrench(self, contacts=None, origin=None) -> np.ndarray:
        """The sum of the forces PyBullet reports at the hand's contact points: force (N) and torque about {H}'s
        origin (N·m), world axes.

        Not the F/T reading (:meth:`wrench`): PyBullet reports no lateral friction for a contact that also
        carries rolling or spinning friction (every pad on the object, the object on the table), though it
        applies it; this sum misses those friction forces. Nor is the sign of the reported friction directions
        reliable: on the plate sliding down the wall they point down, as if the friction pushed the hand along
        (they follow Bullet's own order of the pair's bodies, which ``bodyA`` does not fix). The normal forces
        are right.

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
        # Normal on B points from B to A and pushes the hand away; the friction as PyBullet reports it.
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

    def wrench(self, contacts=None, origin=None) -> np.ndarray:
        """The wrist F/T reading: the external wrench on the hand through all its contacts, normal and friction
        forces alike: force (N) and torque about {H}'s origin (N·m), world axes (MuJoCo's reading).

        From the hand's balance over the last physics step (Newton–Euler over the palm and every link): what
        the contacts applied is the change of the hand's momentum less what gravity and the wrist constraint
        applied. The constraint's force is the one PyBullet applied in that step; the momenta are taken just
        before it (:meth:`_before_last_step`) and now. Zero when the hand touches nothing (a contact-only
        reading, as a gravity-compensated sensor's in quasi-static motion).

        Args:
            contacts: this step's ``getContactPoints(bodyA=hand)``, if already queried (only whether there
                are any is used).
            origin: this step's {H} origin (m, world), if already queried.
        """
        if contacts is None:
            contacts = self._contacts()
        if not contacts or self._momentum_before is None:
            return np.zeros(6)
        origin = np.asarray(self._base_pose()[0] if origin is None else origin, dtype=float)
        dt = self.world.settings.time_step
        linear_before, angular_before = _momenta(*self._momentum_before, self._masses, self._inertias, origin)
        parts = self._parts()
        linear, angular = _momenta(*parts, self._masses, self._inertias, origin)
        gravity = np.array([0.0, 0.0, -GRAVITY])
        weights = self._masses[:, None] * gravity  # N, per part
        constraint = self._constraint_state()
        force = (linear - linear_before) / dt - np.asarray(constraint[:3]) - weights.sum(axis=0)
        # The constraint acts at the base's centre of mass, {H}'s origin: only its pure torque has a moment.
        # getConstraintState gives the force on the hand but the torque with the other sign (measured: a hand
        # hanging still reads the torque of its own weight, not its opposite): the torque on the hand is −τ.
        torque = (angular - angular_before) / dt + np.asarray(constraint[3:]) \
            - np.cross(parts[0] - origin, weights).sum(axis=0)
        return np.concatenate([force, torque])

    def _before_last_step(self) -> None:
        self._momentum_before = self._parts()

    def _parts(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The palm's and every link's centre of mass (m), inertial-frame orientation (xyzw), linear (m/s) and
        angular (rad/s) velocity, world, stacked palm first."""
        position, orientation = self._base_pose()
        linear, angular = self._base_velocity()
        links = self._link_states()
        return (np.array([position, *(s[0] for s in links)]), np.array([orientation, *(s[1] for s in links)]),
                np.array([linear, *(s[6] for s in links)]), np.array([angular, *(s[7] for s in links)]))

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
        state = self.world.client.getLinkState(self.id, self.body.scoop_link, computeForwardKinematics=True)
        pos, orn = np.asarray(state[4]), state[5]
        R = np.asarray(pybullet.getMatrixFromQuaternion(orn)).reshape(3, 3)
        return pos + R[:, 2] * self.scoop.length
