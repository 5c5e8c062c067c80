"""What the grasp controllers share: one method per :class:`~scoop_gym.control.phases.Phase`, called on each
observation, with the phase's start time and the lift's start kept across calls."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from scoop_gym.control.phases import Phase
from scoop_gym.control.signals import Signals


class PhaseController(ABC):
    """A policy that runs a grasp phase by phase; call it on each observation (``action = policy(obs)``).

    It reads only the state observation (or :class:`Signals`), so it drives the env like any agent. A new
    episode (observation time 0) starts it over. Subclasses give one handler per phase
    (:meth:`_phase_handlers`) and move on with :meth:`_enter`.

    Args:
        control_dt: control period, s (the env's ``control_dt``).

    Attributes:
        phase: the current phase.
        phase_start: when it began, s (observation time).
        lift_start: {H}'s position in {W} when the lift began, m, or None before.
        lift_start_time: when the lift began, s.
    """

    def __init__(self, control_dt: float):
        self.dt = control_dt
        self._handlers = self._phase_handlers()
        if set(self._handlers) != set(Phase):
            raise TypeError(f"{type(self).__name__} must handle every phase, got {sorted(self._handlers)}")
        self.reset()

    @abstractmethod
    def _phase_handlers(self) -> dict[Phase, Callable[[Signals], np.ndarray]]:
        """The handler of each phase: ``handler(signals)`` returns the action."""

    def reset(self) -> None:
        """Forget the previous episode."""
        self.phase = Phase.APPROACH
        self.phase_start = 0.0
        self.lift_start: np.ndarray | None = None
        self.lift_start_time = 0.0

    def __call__(self, obs) -> np.ndarray:
        """Action for a state observation, a ``{"state": ..., ...}`` dict (``obs_mode="voxel"``), or a
        :class:`Signals`."""
        if isinstance(obs, dict):
            obs = obs["state"]
        s = obs if isinstance(obs, Signals) else Signals.from_array(obs)
        if s.time <= 1e-9:
            self.reset()
        return self._handlers[self.phase](s)

    def _enter(self, phase: Phase, s: Signals) -> None:
        """Begin ``phase`` now."""
        self.phase = phase
        self.phase_start = s.time
