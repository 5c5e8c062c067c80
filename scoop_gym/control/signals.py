"""What a scoop grasp controller sees: the sensor readings, also the env's state observation.

Every vector is in the task frame {W} (scoop_gym.scene.scene): x_W into the wall, z_W up,
origin on the wall face at table height.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scoop_gym.control.phases import Phase

# name -> width of each field of the state observation, in order.
STATE_LAYOUT: tuple[tuple[str, int], ...] = (
    ("phase", len(Phase)),  # one-hot of the env's phase
    ("force", 3),  # external force on the hand at the wrist F/T, N, {W}
    ("torque", 3),  # external torque about {H}'s origin, N·m, {W} axes
    ("hand_position", 3),  # {H} origin in {W}, m
    ("hand_velocity", 3),  # m/s, {W}
    ("closure_command", 1),  # σ commanded, [0, 1]
    ("closure", 1),  # measured finger closure, ≈ σ when free, less when blocked
    ("hinge", 1),  # scoop hinge deflection, rad (≤ 0 when the wall pushes the plate)
    ("object_size", 2),  # perceived object height and depth (extent along x_W), m
    ("scoop_length", 1),  # length of the mounted scoop, m (0: none)
    ("time", 1),  # time since reset, s
)
STATE_SIZE = sum(n for _, n in STATE_LAYOUT)
_PHASE_OF = tuple(Phase)  # index -> phase, without the enum's call
# name -> (first index, end) of each field in the state observation
_SPANS = {name: (sum(n for _, n in STATE_LAYOUT[:k]), sum(n for _, n in STATE_LAYOUT[:k + 1]))
          for k, (name, _) in enumerate(STATE_LAYOUT)}


@dataclass
class Signals:
    """One control step's readings (SI units, {W} frame)."""

    phase: Phase
    force: np.ndarray
    torque: np.ndarray
    hand_position: np.ndarray
    hand_velocity: np.ndarray
    closure_command: float
    closure: float
    hinge: float
    object_size: np.ndarray
    scoop_length: float
    time: float

    def to_array(self) -> np.ndarray:
        """The flat float32 state observation (layout STATE_LAYOUT)."""
        onehot = np.zeros(len(Phase))
        onehot[int(self.phase)] = 1.0
        parts = [onehot, self.force, self.torque, self.hand_position, self.hand_velocity,
                 [self.closure_command], [self.closure], [self.hinge], self.object_size, [self.scoop_length],
                 [self.time]]
        return np.concatenate([np.asarray(p, dtype=float).ravel() for p in parts]).astype(np.float32)

    @classmethod
    def from_array(cls, obs: np.ndarray) -> Signals:
        """Parse a state observation back into named readings."""
        obs = np.asarray(obs, dtype=float)
        if obs.shape != (STATE_SIZE,):
            raise ValueError(f"a state observation has shape ({STATE_SIZE},), got {obs.shape}")
        values = obs.tolist()  # the scalars as Python floats (a controller reads them every step)
        span = _SPANS

        def vector(name):
            start, end = span[name]
            return obs[start:end]

        return cls(
            phase=_PHASE_OF[int(np.argmax(vector("phase")))],
            force=vector("force"), torque=vector("torque"), hand_position=vector("hand_position"),
            hand_velocity=vector("hand_velocity"), closure_command=values[span["closure_command"][0]],
            closure=values[span["closure"][0]], hinge=values[span["hinge"][0]], object_size=vector("object_size"),
            scoop_length=values[span["scoop_length"][0]], time=values[span["time"][0]],
        )
