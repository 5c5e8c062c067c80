"""Soft hands as pseudo-rigid-body chains: the engine-neutral specs and drive laws that both engines build.

Frames. The hand frame {H} has its origin at the centre of the palm surface; z_H is the
approach direction (out of the palm, pointing down in a top grasp), x_H points from the
finger side toward the scoop side, y_H = z_H × x_H. The palm occupies z_H ∈ [-palm_z, 0].

Model (docs/modelling.md). Each phalanx is a rigid box on an elastic revolute joint. The
joint torque is that of a tendon against the joint's spring, τ = r·T − k·q: with the
tendon's tension T = σ·T_max and k = r·T_max / q_closed this is τ = k·(σ·q_closed − q), the
SSG's tendon (equal tension through a differential) and the SoftHand's adaptive synergy
(τ = K(σ q_syn − q)) alike. Free, a finger comes to rest at σ·q_closed; blocked, each joint
presses with its spring torque and the distal joints keep closing, so fingers wrap around
objects and stop independently, and an open finger that meets the table yields. σ is the
tendon motor's state: it moves toward the commanded closure at most 1/closure_time per
second (:meth:`scoop_gym.sim.world.Hand.drive_step`). On PyBullet the spring is applied through
PyBullet's implicit position motor toward σ·q_closed, whose force limit is set every physics
step to k·|σ·q_closed − q|: explicit spring torques on phalanges this light (5–16 g) were
found to integrate unstably (docs/modelling.md; ``sim/bullet/hand.py``). MuJoCo's hand is in
``sim/mujoco/model.py``.

The scoop is a thin rigid plate on a passive flexible hinge about its width axis (the SSG's
flexible hinge, the adapter's hinge on the SoftHand), modelled as a torque-limited joint:
it holds the plate at its rest angle until the yield torque, then swings. The plate's own
bending is a compliant contact, which sets the normal force against the wall.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class JointSpec:
    """One compliant joint and the phalanx it carries.

    Attributes:
        length: phalanx length along the link's z axis, m (0 for a massless abduction link).
        width: phalanx width (along y of the link), m.
        thickness: phalanx thickness (along x of the link), m.
        mass: phalanx mass, kg.
        axis: joint axis in the link frame.
        closed: joint angle at full closure (synergy / tendon reference at σ = 1), rad.
        lower: lower joint limit, rad.
        upper: upper joint limit, rad.
        max_torque: the drive's torque on the joint held at 0 under full tension, r·T_max, N·m.
        passive: a passive spring joint (abduction): reference 0 whatever σ.
        stiffness: the joint's spring, N·m/rad; None: ``max_torque / |closed|``, the spring
            against which full tension brings the free joint to ``closed``. Passive joints
            and joints with ``closed = 0`` must give it.
    """

    length: float
    width: float
    thickness: float
    mass: float
    axis: tuple[float, float, float] = (0.0, 1.0, 0.0)
    closed: float = 1.2
    lower: float = -0.2
    upper: float = 1.6
    max_torque: float = 0.3
    passive: bool = False
    stiffness: float | None = None

    @property
    def spring(self) -> float:
        """The joint's spring stiffness k, N·m/rad."""
        if self.stiffness is not None:
            return self.stiffness
        if self.passive or self.closed == 0.0:
            raise ValueError("a passive joint or one with closed = 0 needs an explicit stiffness")
        return self.max_torque / abs(self.closed)


@dataclass(frozen=True)
class FingerSpec:
    """A finger: a chain of joints from a base point on the palm.

    Attributes:
        name: finger name.
        base: position of the first joint in {H}, m.
        base_rpy: orientation of the first joint frame in {H} (roll, pitch, yaw), rad.
            With zero rotation the finger points along +z_H and flexes toward +x_H.
        joints: the joints from proximal to distal.
    """

    name: str
    base: tuple[float, float, float]
    base_rpy: tuple[float, float, float]
    joints: tuple[JointSpec, ...]


@dataclass(frozen=True)
class HandSpec:
    """Geometry, masses and drive limits of one hand.

    Attributes:
        name: hand id (``"ssg"`` or ``"softhand"``).
        palm_size: palm box (x, y, z) size, m.
        palm_mass: kg.
        palm_center_x: x_H of the palm box's centre, m ({H} is the grasp centre, which on the
            SoftHand lies toward the scoop side of the palm).
        fingers: the fingers.
        finger_friction: friction multiplier of the finger pads (silicone).
        hinge_gain: position gain of the scoop hinge's motor at a 240 Hz physics step (fraction
            of the angle error corrected per step below the yield torque). PyBullet's gains act
            per step: :func:`gain_for` rescales it so that the hinge behaves the same at any step.
        joint_damping_time: damping of every finger joint as a time constant t_d, s: the joint's
            damping is c = k·t_d (N·m·s/rad), so a free joint relaxes toward its reference at
            (reference − q)/t_d. See docs/modelling.md ("Joint damping").
        closure_time: time the tendon (synergy) motor takes from open to fully closed, s.
        scoop_mount_z: z_H of the scoop hinge (negative: above the palm surface), m.
        hinge_yield: torque at which the scoop hinge yields, N·m: below it the flexure holds the
            plate at its rest angle, above it the plate swings (toward the fingers when the wall
            pushes it, toward the wall when a squeezed object does, up to its stop).
        hinge_stop: rest angle of the plate, rad: its tip leans this much toward the wall.
        hinge_range: how far the hinge can yield toward the fingers past parallel, rad; it
            can yield toward the wall by as much as it leans (to parallel-plus-lean).
        plate_stiffness: contact stiffness of the scoop plate (its bending), N/m.
        plate_damping: its contact damping, N·s/m.
        pad_contact_radius: radius a of a pad's contact patch under a grasp's load, m (Hertz
            contact of a silicone pad, see docs/modelling.md).
        pad_loss_factor: the pad material's loss factor (viscoelastic hysteresis), which sets
            its rolling resistance arm ``loss · a``.
        pad_stiffness: contact stiffness of the soft finger pads and palm, N/m.
        pad_damping: their contact damping, N·s/m.
        scoop_friction: friction multiplier of the scoop plate (ABS); PyBullet multiplies
            the two bodies' coefficients, see docs/modelling.md.
        color: RGBA of the hand.
    """

    name: str
    palm_size: tuple[float, float, float]
    palm_mass: float
    palm_center_x: float
    fingers: tuple[FingerSpec, ...]
    finger_friction: float = 1.6
    hinge_gain: float = 0.3
    joint_damping_time: float = 0.035
    closure_time: float = 1.0
    scoop_mount_z: float = -0.005
    hinge_yield: float = 0.8
    hinge_stop: float = 0.05
    hinge_range: float = 0.5
    scoop_friction: float = 0.8
    plate_stiffness: float = 3000.0
    plate_damping: float = 30.0
    pad_contact_radius: float = 0.0045
    pad_loss_factor: float = 0.1
    pad_stiffness: float = 4000.0
    pad_damping: float = 40.0
    color: tuple[float, float, float, float] = (0.25, 0.25, 0.28, 1.0)

    @property
    def n_joints(self) -> int:
        """Number of finger joints (excluding the scoop hinge)."""
        return sum(len(f.joints) for f in self.fingers)


SCOOP_COLOR = (0.95, 0.55, 0.1, 1.0)


def box_inertia(mass: float, size) -> list[float]:
    """Principal moments (kg·m²) of a solid box of full ``size`` (x, y, z), m: the mass distribution of a palm,
    plate or phalanx (thickness × width × length) on both engines, whatever the part's collision shape."""
    x, y, z = size
    return [mass / 12 * (y * y + z * z), mass / 12 * (x * x + z * z), mass / 12 * (x * x + y * y)]

REFERENCE_STEP = 1.0 / 240.0  # s, the time step the per-step gains are quoted at


def gain_for(gain: float, time_step: float) -> float:
    """A per-step gain quoted at 240 Hz, rescaled for ``time_step`` (s): same response per second."""
    return 1.0 - (1.0 - gain) ** (time_step / REFERENCE_STEP)


def finger_gain_for(damping_time: float, time_step: float) -> float:
    """Position gain of a finger joint's motor at ``time_step`` (s) for damping time ``damping_time`` (s).

    PyBullet's position motor drives the joint velocity toward ``gain · (target − q) / dt``
    (velocity gain 1; measured), within its force limit. With gain ``dt / t_d`` that velocity is
    ``(target − q) / t_d``, the velocity at which a spring k and a damper c = k·t_d balance, at
    any time step (``sim/bullet/hand.py``'s ``spring_limits`` sets the limits).
    """
    return min(1.0, time_step / damping_time)
