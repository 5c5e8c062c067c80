"""The scoop grasp task: which phase the trial is in, whether it succeeded, and why not.

The task watches the physical state only (not the controller's intentions), so it judges
a scripted policy and a learning agent alike. Success (SPEC §2): the object is picked up
and carried to the final position without falling — here, its centre of mass is at least
``lift_height`` above where it started and ``carry_distance`` farther from the wall, the
hand touches it, and this lasts ``hold_time``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from scoop_gym.control.phases import Phase


def max_tip_height(object_height: float) -> float:
    """Highest the scoop tip may end beside an object of this height (m) and still count as under it.

    1 cm below the object's top, but never above half its height: for objects under 2 cm (a
    6 mm wrench) "1 cm below the top" is under the table, and a plate resting on the table
    beside them is where it should be.
    """
    return max(object_height - 0.01, 0.5 * object_height)

@dataclass(frozen=True)
class SuccessCriteria:
    """Thresholds of the success test and the failure detectors (SI units).

    Attributes:
        lift_height: COM rise that counts as lifted, m.
        carry_distance: COM displacement away from the wall that counts as carried, m.
        hold_time: how long both must hold, s.
        knock_distance: object displacement before closing that counts as knocked, m.
        knock_tilt: object tilt before closing that counts as knocked, rad.
        max_speed: any body faster than this is a physics blow-up, m/s.
        release_height: hand rise after closing beyond which an object no longer touched by the
            hand counts as lost (the episode ends early), m.
        require_wall_contact: a grasp that closes without having touched the wall fails
            (``no_wall_contact``). True for the scoop grasp; False for a grasp from a chosen hand pose
            (:mod:`scoop_gym.control.pose_grasp`), which need not use the wall.
    """

    lift_height: float = 0.06
    carry_distance: float = 0.03
    hold_time: float = 0.25
    knock_distance: float = 0.03
    knock_tilt: float = 0.35
    max_speed: float = 5.0
    release_height: float = 0.03
    require_wall_contact: bool = True


@dataclass
class TaskState:
    """What the task has seen so far in one episode."""

    phase: Phase = Phase.APPROACH
    touched_wall: bool = False
    close_height: float | None = None
    held_time: float = 0.0
    max_rise: float = 0.0
    flags: list[str] = field(default_factory=list)


@dataclass(frozen=True)
class Evaluation:
    """One step's verdict; reward and ``info`` are both built from it."""

    phase: Phase
    is_success: bool
    terminated: bool
    failure_reason: str | None
    object_rise: float
    object_carry: float
    object_held: bool


class ScoopTask:
    """Phase monitor and success test for one episode.

    Args:
        criteria: thresholds.
        control_dt: control period, s.
    """

    def __init__(self, criteria: SuccessCriteria, control_dt: float):
        self.criteria = criteria
        self.dt = control_dt
        self.reset(np.zeros(3), np.array([0.0, 0.0, 1.0]))

    def reset(self, object_com_w: np.ndarray, object_up: np.ndarray) -> None:
        """Start an episode; positions in {W}, m."""
        self.state = TaskState()
        self.start_com = np.asarray(object_com_w, dtype=float)
        self.start_up = np.asarray(object_up, dtype=float)
        self._start_com = self.start_com.tolist()
        self._start_up = self.start_up.tolist()

    def _flag(self, reason: str) -> None:
        if reason not in self.state.flags:
            self.state.flags.append(reason)

    def update(self, *, hand_z: float, closure_command: float, touching_wall: bool, object_com_w: np.ndarray,
               object_up: Callable[[], np.ndarray], hand_touches_object: bool,
               scoop_tip_w: Callable[[], np.ndarray | None],
               object_height: float, max_speed: float, finite: bool) -> Evaluation:
        """Advance the monitor by one control step.

        Args:
            hand_z: height of {H}'s origin, m.
            closure_command: σ commanded.
            touching_wall: the hand (scoop included) touches the wall.
            object_com_w: object centre of mass in {W}, m.
            object_up: returns the object's body z axis in the world (for its tilt); called only before the
                close, the steps that test for a knocked object.
            hand_touches_object: any hand–object contact.
            scoop_tip_w: returns the centre of the scoop's free edge in {W}, m, or None without a scoop;
                called only at the close, the one step that needs it (a link query saved on the others).
            object_height: object height, m.
            max_speed: largest linear speed of any dynamic body, m/s.
            finite: every reading is finite.
        """
        c, st = self.criteria, self.state
        st.touched_wall |= touching_wall
        # Phase: monotone, from the physical state.
        if st.phase == Phase.APPROACH and st.touched_wall:
            st.phase = Phase.SLIDE
        if st.phase < Phase.CLOSE and closure_command >= 0.5:
            st.phase = Phase.CLOSE
            st.close_height = hand_z
            if not st.touched_wall and c.require_wall_contact:
                self._flag("no_wall_contact")
            tip = scoop_tip_w()
            if tip is not None:
                # The plate must be beside the object (between it and the wall), not on top of it.
                if tip[2] > max_tip_height(object_height) or tip[0] < self.start_com[0]:
                    self._flag("scoop_did_not_fit")
        if st.phase == Phase.CLOSE and st.close_height is not None and hand_z > st.close_height + 0.01:
            st.phase = Phase.LIFT

        # Scalar maths: this runs every control step, and numpy's call overhead on 3-vectors is most of its cost.
        x, y, z = object_com_w.tolist()
        x0, y0, z0 = self._start_com
        rise = z - z0
        carry = x0 - x
        st.max_rise = max(st.max_rise, rise)
        if st.phase < Phase.CLOSE:
            moved = math.hypot(x - x0, y - y0)
            ux, uy, uz = object_up().tolist()
            sx, sy, sz = self._start_up
            tilt = math.acos(min(max(ux * sx + uy * sy + uz * sz, -1.0), 1.0))
            if moved > c.knock_distance or tilt > c.knock_tilt:
                self._flag("hit_object")

        if not finite or max_speed > c.max_speed:
            return Evaluation(st.phase, False, True, "unstable", rise, carry, hand_touches_object)

        lifted = rise >= c.lift_height and carry >= c.carry_distance and hand_touches_object
        st.held_time = st.held_time + self.dt if lifted else 0.0
        success = st.held_time >= c.hold_time - 1e-9
        if success:
            return Evaluation(st.phase, True, True, None, rise, carry, True)
        terminated = "hit_object" in st.flags
        # Decided early: the hand has lifted away and nothing of it touches the object any more.
        if (st.phase == Phase.LIFT and not hand_touches_object and st.close_height is not None
                and hand_z > st.close_height + c.release_height):
            terminated = True
            if not st.flags:
                self._flag("dropped" if st.max_rise >= 0.02 else "slip_during_lift")
        return Evaluation(st.phase, False, terminated, self.failure_reason() if terminated else None, rise, carry,
                          hand_touches_object)

    def failure_reason(self) -> str:
        """Why the episode has not succeeded (called when it ends unsuccessfully)."""
        st = self.state
        if st.flags:
            return st.flags[0]
        if not st.touched_wall and self.criteria.require_wall_contact:
            return "no_wall_contact"
        if st.phase == Phase.LIFT:
            if st.max_rise < 0.01:
                return "slip_during_lift"
            if st.max_rise >= 0.02:
                return "dropped"
            return "not_lifted_enough"
        return "not_lifted_enough"
