"""A grasp from a chosen hand pose, without a scoop: the no-scoop reference of the experiments.

The source compared the SoftHand with a scoop against the SoftHand without one, grasping from
an optimized hand pose ``[x, y, z, γ]`` whose hand does not penetrate the wall (SPEC §2, issue 4
Exp 3). Here the hand starts where ``ScoopGrasp-v0`` puts it (above the object, next to the
wall), turned by ``γ`` (the env's ``hand_yaw``); :class:`PoseGraspController` moves it over the
target, lowers it until it reaches the target height or something below pushes back, closes,
then lifts and carries away from the wall like the scoop grasp. Success is judged by the same
task, without the scoop grasp's wall-contact requirement (``require_wall_contact=False``).

Frames: {W} is the task frame (origin on the wall face at table height, x_W into the wall, y_W
along it, z_W up); {H} the hand frame (z_H down in a top grasp).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from scoop_gym.control.action import encode_action
from scoop_gym.control.controller import PhaseController
from scoop_gym.control.phases import Phase
from scoop_gym.control.scripted import LIFT_ACCELERATION, lift_and_carry
from scoop_gym.control.signals import Signals
from scoop_gym.hands.base import HandSpec
from scoop_gym.hands.kinematics import finger_chains

# Search ranges of the pose's height and turn (see HandPose), SI units. Where the object lies under the hand is
# drawn over the open hand's footprint (:func:`hand_footprint`), not in a fixed box: with {H} 30 mm from the
# SoftHand's heel its fingers span 64–154 mm from {H}, beyond any fixed box around {H} of the size of a palm.
POSE_BOUNDS = {"z": (-0.02, 0.05), "yaw": (-math.pi, math.pi)}


@dataclass(frozen=True)
class HandPose:
    """Where the hand grasps from, relative to the object in {W}.

    Attributes:
        x: {H} origin toward the wall from the object's centre, m.
        y: {H} origin along the wall from the object's centre, m.
        z: {H} origin above the object's top, m (negative: the descent stops on contact first).
        yaw: turn of the hand about the vertical from the scoop-grasp orientation (x_H into the
            wall), rad.
    """

    x: float
    y: float
    z: float
    yaw: float

    def __post_init__(self):
        for name, value in asdict(self).items():
            if not math.isfinite(float(value)):
                raise ValueError(f"HandPose.{name} must be finite, got {value!r}")

    def to_dict(self) -> dict:
        return asdict(self)

    def target_w(self, object_center_w, object_height: float) -> np.ndarray:
        """The {H} origin the controller drives to, in {W}, m."""
        c = np.asarray(object_center_w, dtype=float)
        return np.array([c[0] + self.x, c[1] + self.y, object_height + self.z])


def hand_points(spec: HandSpec) -> tuple[np.ndarray, np.ndarray]:
    """Points of the open hand in {H}: the palm box's corners and the open fingers' centre lines.

    Returns ``(points (m, 3), m; radius (m,), m)`` — the radius is the phalanx half thickness (0 at
    palm corners).
    """
    px, py, pz = spec.palm_size
    corners = np.array([[spec.palm_center_x + sx * px / 2, sy * py / 2, sz]
                        for sx in (-1, 1) for sy in (-1, 1) for sz in (-pz, 0.0)])
    points, radii = [corners], [np.zeros(len(corners))]
    for chain in finger_chains(spec):
        p, _, r = chain.phalanx_points(np.zeros((1, chain.n_joints)))
        points.append(p[0])
        radii.append(r)
    return np.vstack(points), np.concatenate(radii)


def hand_rotation_w(yaw: float) -> np.ndarray:
    """{H} in {W} for a top grasp turned by ``yaw`` (no scoop): x_H into the wall at yaw 0, z_H down."""
    c, s = math.cos(yaw), math.sin(yaw)
    down = np.diag([1.0, -1.0, -1.0])  # a half turn about x: z_H points down
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ down


def hand_footprint(spec: HandSpec) -> tuple[tuple[float, float], tuple[float, float]]:
    """The open hand's extent in the palm plane: ``((x_min, x_max), (y_min, y_max))`` in {H}, m.

    The palm box and the open fingers' centre lines widened by their half thickness: every place under the
    open hand where an object's centre could sit.
    """
    points, radii = hand_points(spec)
    lo, hi = points[:, :2] - radii[:, None], points[:, :2] + radii[:, None]
    return (float(lo[:, 0].min()), float(hi[:, 0].max())), (float(lo[:, 1].min()), float(hi[:, 1].max()))


def grasp_centre(spec: HandSpec) -> tuple[float, float]:
    """Where the hand closes on an object: the centroid of its fingertips at half closure, in the palm plane,
    ``(x_H, y_H)``, m.

    Physical reason: the fingers and the thumb meet about there (on the SoftHand the thumb tip reaches the index
    tip near σ = 0.5), so an object centred under it is enclosed; {H} itself is the scoop's reference, 30 mm
    from the SoftHand's heel, not the centre of its power grasp.
    """
    tips = []
    for finger, chain in zip(spec.fingers, finger_chains(spec), strict=True):
        q = np.clip(0.5 * chain.closed, [j.lower for j in finger.joints], [j.upper for j in finger.joints])
        origins, rotations = chain.link_frames(q[None])
        tips.append(origins[0, -1] + rotations[0, -1, :, 2] * chain.lengths[-1])
    x, y = np.mean(tips, axis=0)[:2]
    return float(x), float(y)


def pose_for_object_at(p_h, z: float, yaw: float) -> HandPose:
    """The pose that puts the object's centre at ``p_h = (x_H, y_H)`` (m) under a hand turned by ``yaw`` (rad),
    its palm ``z`` (m) above the object's top."""
    offset = hand_rotation_w(yaw) @ np.array([p_h[0], p_h[1], 0.0])  # object centre from {H}, in {W}
    return HandPose(float(-offset[0]), float(-offset[1]), float(z), float(yaw))


def wall_clearance(spec: HandSpec, pose: HandPose, object_center_w, object_height: float) -> float:
    """Distance from the open hand at ``pose`` to the wall face, m; negative where it penetrates the wall."""
    points, radii = hand_points(spec)
    world = pose.target_w(object_center_w, object_height) + points @ hand_rotation_w(pose.yaw).T
    return float(-(world[:, 0] + radii).max())


@dataclass(frozen=True)
class PoseGraspGains:
    """Speeds, thresholds and timings of :class:`PoseGraspController` (SI units)."""

    move_speed: float = 0.10  # m/s, over the target
    descend_speed: float = 0.08  # m/s, to the target (down, or up where it is above the start)
    tolerance: float = 0.003  # m, target reached
    stop_force: float = 3.0  # N upward: something below, stop the descent
    close_time: float = 1.2  # s: the tendon motor's 1 s closure and 0.2 s for the squeeze to settle
    lift_height: float = 0.10  # m
    carry_distance: float = 0.06  # m, away from the wall
    lift_speed: float = 0.15  # m/s
    lift_acceleration: float = LIFT_ACCELERATION  # m/s²
    move_timeout: float = 1.0  # s
    descend_timeout: float = 1.5  # s


class PoseGraspController(PhaseController):
    """Move over ``target_w``, lower to it, close, lift and carry away from the wall.

    Its phases: APPROACH moves over the target, SLIDE lowers onto it, CLOSE and LIFT as in the scoop grasp.

    Args:
        control_dt: control period, s.
        target_w: the {H} origin's target in {W}, m (:meth:`HandPose.target_w`).
        gains: speeds and thresholds.
    """

    def __init__(self, control_dt: float, target_w, gains: PoseGraspGains | None = None):
        self.target = np.asarray(target_w, dtype=float)
        self.gains = gains or PoseGraspGains()
        super().__init__(control_dt)

    def _phase_handlers(self):
        return {Phase.APPROACH: self._move, Phase.SLIDE: self._descend, Phase.CLOSE: self._close,
                Phase.LIFT: self._lift}

    def _toward(self, error: np.ndarray, speed: float) -> np.ndarray:
        """Velocity along ``error`` at ``speed``, slowing down over the last centimetre."""
        norm = float(np.linalg.norm(error))
        if norm < 1e-9:
            return np.zeros(3)
        return error / norm * min(speed, speed * norm / 0.01)

    def _move(self, s: Signals) -> np.ndarray:
        g = self.gains
        error = self.target[:2] - np.asarray(s.hand_position[:2])
        if np.linalg.norm(error) < g.tolerance or s.time - self.phase_start > g.move_timeout:
            self._enter(Phase.SLIDE, s)
            return self._descend(s)
        v = self._toward(np.array([error[0], error[1], 0.0]), g.move_speed)
        return encode_action(v, 0.0)

    def _descend(self, s: Signals) -> np.ndarray:
        g = self.gains
        error = self.target - np.asarray(s.hand_position)
        blocked = float(s.force[2]) > g.stop_force  # pushed up from below: the object or the table
        if np.linalg.norm(error) < g.tolerance or blocked or s.time - self.phase_start > g.descend_timeout:
            self._enter(Phase.CLOSE, s)
            return self._close(s)
        return encode_action(self._toward(error, g.descend_speed), 0.0)

    def _close(self, s: Signals) -> np.ndarray:
        if s.time - self.phase_start > self.gains.close_time:
            self._enter(Phase.LIFT, s)
            self.lift_start = np.array(s.hand_position)
            self.lift_start_time = s.time
            return self._lift(s)
        # Ease off a push into the object or the table while the fingers close.
        v_up = float(np.clip(0.004 * (float(s.force[2]) - self.gains.stop_force), 0.0, 0.03))
        return encode_action([0.0, 0.0, v_up], 1.0)

    def _lift(self, s: Signals) -> np.ndarray:
        g = self.gains
        return lift_and_carry(s, self.lift_start, g.lift_height, g.carry_distance, g.lift_speed,
                              s.time - self.lift_start_time, g.lift_acceleration)
