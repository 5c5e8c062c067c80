"""The reference scoop grasp controller: a hybrid force–velocity state machine.

It reads only the state observation (wrist F/T, hand pose and closure, in {W}), so it
drives ``ScoopGrasp-v0`` like any agent (``action = policy(obs)``) and runs outside the env
on any source of :class:`~scoop_gym.control.signals.Signals`.

Sequence (SPEC §2, §5): approach the wall until the normal force crosses a threshold;
slide down at constant speed while a PI loop on the normal force sets the speed into the
wall; stop when something below pushes back (the palm on the object, the scoop or the
fingertips on the table) and close; lift, carry away from the wall, hold.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from scoop_gym.control.action import encode_action
from scoop_gym.control.controller import PhaseController
from scoop_gym.control.phases import Phase
from scoop_gym.control.signals import Signals

LIFT_ACCELERATION = 1.0
"""m/s²: a collaborative arm's (UR5 / iiwa class) Cartesian acceleration in pick and place; the lift
and carry speed up and slow down at this rate instead of stepping to their speed."""


@dataclass(frozen=True)
class ControllerGains:
    """Set-points, gains and timeouts of the scripted controller (SI units).

    Attributes:
        approach_speed: speed toward the wall, m/s.
        contact_force: normal force that ends the approach, N.
        slide_speed: downward speed along the wall, m/s.
        normal_force: normal force held during the slide, N.
        kp: proportional gain of the normal-force loop, (m/s)/N.
        ki: integral gain, (m/s)/(N·s).
        stop_force: upward force that ends the slide (something below), N, on top of wall friction.
        close_time: time given to the fingers to close, s: the hands' tendon motors close in
            ``HandSpec.closure_time`` (1 s), and the squeeze settles in another 0.2 s.
        lift_height: how far to lift before carrying, m.
        carry_distance: how far to carry away from the wall, m.
        lift_speed: lift and carry speed, m/s.
        lift_acceleration: the arm's largest acceleration while lifting and carrying, m/s².
        approach_timeout, slide_timeout: per-phase timeouts, s.
    """

    approach_speed: float = 0.10
    contact_force: float = 1.0
    slide_speed: float = 0.08
    normal_force: float = 2.0
    kp: float = 0.02
    ki: float = 0.4
    stop_force: float = 3.0
    close_time: float = 1.2
    lift_height: float = 0.10
    carry_distance: float = 0.06
    lift_speed: float = 0.15
    lift_acceleration: float = LIFT_ACCELERATION
    approach_timeout: float = 0.8
    slide_timeout: float = 1.5


class ScoopGraspController(PhaseController):
    """Scripted hybrid force–velocity policy; call it on each observation.

    Args:
        control_dt: control period, s (the env's ``control_dt``).
        gains: set-points and gains.
    """

    def __init__(self, control_dt: float, gains: ControllerGains | None = None):
        self.gains = gains or ControllerGains()
        super().__init__(control_dt)

    def _phase_handlers(self):
        return {Phase.APPROACH: self._approach, Phase.SLIDE: self._slide, Phase.CLOSE: self._close,
                Phase.LIFT: self._lift}

    def reset(self) -> None:
        """Forget the previous episode."""
        super().reset()
        self.integral = 0.0  # the normal-force loop's integral, N·s

    # Wall contact pushes the hand along -x_W: the normal force is -F_x.
    @staticmethod
    def _normal_force(s: Signals) -> float:
        return -float(s.force[0])

    def _enter(self, phase: Phase, s: Signals) -> None:
        super()._enter(phase, s)
        self.integral = 0.0

    def _elapsed(self, s: Signals) -> float:
        return s.time - self.phase_start

    def _approach(self, s: Signals) -> np.ndarray:
        g = self.gains
        if self._normal_force(s) > g.contact_force or self._elapsed(s) > g.approach_timeout:
            self._enter(Phase.SLIDE, s)
            return self._slide(s)
        return encode_action([g.approach_speed, 0.0, 0.0], 0.0)

    def _force_loop(self, s: Signals) -> float:
        g = self.gains
        error = g.normal_force - self._normal_force(s)
        # Clamp the integral (anti-windup after an impact spike) and the resulting speed.
        self.integral = _clip(self.integral + error * self.dt, -0.1, 0.1)
        return _clip(g.kp * error + g.ki * self.integral, -0.05, 0.05)

    def _slide(self, s: Signals) -> np.ndarray:
        g = self.gains
        # Wall friction resists the slide too: only an upward push beyond it means "something below".
        upward = float(s.force[2])
        if upward > g.stop_force + 0.6 * self._normal_force(s) or self._elapsed(s) > g.slide_timeout:
            self._enter(Phase.CLOSE, s)
            return self._close(s)
        return encode_action([self._force_loop(s), 0.0, -g.slide_speed], 0.0)

    def _close(self, s: Signals) -> np.ndarray:
        if self._elapsed(s) > self.gains.close_time:
            self._enter(Phase.LIFT, s)
            self.lift_start = np.array(s.hand_position)
            self.lift_start_time = s.time
            return self._lift(s)
        # Ease off what the slide pressed into the object or the table while the fingers close.
        upward = float(s.force[2]) - 0.6 * self._normal_force(s)
        v_up = _clip(0.004 * (upward - self.gains.stop_force), 0.0, 0.03)
        return encode_action([0.0, 0.0, v_up], 1.0)

    def _lift(self, s: Signals) -> np.ndarray:
        g = self.gains
        return lift_and_carry(s, self.lift_start, g.lift_height, g.carry_distance, g.lift_speed,
                              s.time - self.lift_start_time, g.lift_acceleration)


def lift_and_carry(s: Signals, lift_start: np.ndarray, lift_height: float, carry_distance: float,
                   lift_speed: float, elapsed: float, acceleration: float = LIFT_ACCELERATION) -> np.ndarray:
    """Fingers closed; lift ``lift_height`` (m) above ``lift_start`` ({W}) and carry ``carry_distance`` (m) away
    from the wall, both at once, at up to ``lift_speed`` up and half of it away (m/s).

    Each motion follows a trapezoidal profile: from rest it speeds up at ``acceleration`` (m/s²; ``elapsed``, s,
    is the time since the lift began) and slows down at the same rate to stop at its distance. Lifting and
    pulling away together lets the object leave the wall at once, so wall friction does not hold it back, while
    a scoop stays between object and wall.
    """
    rise = s.hand_position[2] - lift_start[2]
    away = lift_start[0] - s.hand_position[0]
    v = np.zeros(3)
    v[2] = _trapezoid(lift_height - rise, lift_speed, elapsed, acceleration)
    v[0] = -_trapezoid(carry_distance - away, 0.5 * lift_speed, elapsed, acceleration)
    return encode_action(v, 1.0)


def _clip(x: float, low: float, high: float) -> float:
    """``float(np.clip(x, low, high))`` for a scalar (signed zeros and NaN alike), without numpy's 2-3 µs a call
    (the slide makes two each control step)."""
    return min(max(float(x), low), high)


def _trapezoid(remaining: float, top_speed: float, elapsed: float, acceleration: float) -> float:
    """Speed (m/s) of a move with ``remaining`` m to go: ramps up from rest, caps at ``top_speed``, ramps down."""
    if remaining <= 0.0:
        return 0.0
    return min(top_speed, acceleration * max(elapsed, 0.0), math.sqrt(2.0 * acceleration * remaining))
