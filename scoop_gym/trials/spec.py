"""What a trial is and what it gave: :class:`TrialSpec` (picklable, the key of a resumable log) and
:class:`TrialOutcome`."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, is_dataclass

from scoop_gym.design import ScoopDesign
from scoop_gym.objects import ObjectSpec
from scoop_gym.provenance import result_stamp
from scoop_gym.sim import DEFAULT_ENGINE


@dataclass(frozen=True)
class TrialOutcome:
    """The result of one trial."""

    hand: str
    scoop: str
    object: str
    seed: int
    wall_angle: float
    gap: float
    success: bool
    failure_reason: str | None
    steps: int
    final_phase: str
    engine: str = DEFAULT_ENGINE

    def to_dict(self) -> dict:
        return asdict(self)


def _plain(value):
    """A name, a bool, or a variant's fields (a dataclass, as a dict): what a key holds."""
    return asdict(value) if is_dataclass(value) and not isinstance(value, type) else value


def hand_name(hand) -> str:
    """The hand's name, of a name or a ``HandSpec``."""
    return hand if isinstance(hand, str) else hand.name


@dataclass(frozen=True)
class TrialSpec:
    """One trial to run (picklable, sent to pool workers).

    ``hand`` is a hand name or a ``HandSpec`` variant of one; ``randomize`` a bool or a ``Randomization`` (the
    sensitivity study's variants); the key then holds the variant's every field.
    """

    hand: str | object
    scoop_name: str
    scoop: ScoopDesign | None
    obj: ObjectSpec
    seed: int
    wall_angle: float | None
    gap: float | None
    randomize: bool | object = True
    solver: object = None
    object_yaw: float | None = None  # None: the object faces the wall (ScoopGraspEnv's object_yaw)
    hand_pose: object = None  # a HandPose: grasp from that pose (PoseGraspController) instead of the scoop grasp
    engine: str = DEFAULT_ENGINE  # "pybullet" or "mujoco" (scoop_gym.sim.ENGINES)

    def key(self) -> str:
        """Identifies the trial in a resumable log: everything its outcome depends on."""
        design = None if self.scoop is None else self.scoop.to_dict()
        fields = [_plain(self.hand), self.scoop_name, design, self.obj.to_dict(), self.seed, self.wall_angle,
                  self.gap, _plain(self.randomize), None if self.solver is None else vars(self.solver)]
        if self.object_yaw is not None:  # appended only when set: keys of older logs stay valid
            fields.append(self.object_yaw)
        if self.hand_pose is not None:
            fields.append(self.hand_pose.to_dict())
        if self.engine != DEFAULT_ENGINE:  # appended only for MuJoCo: PyBullet keys of older logs stay valid
            fields.append(self.engine)
        # Physics version and dependency set (and the MuJoCo port's version): logs of other physics or other
        # releases run again, never reused.
        fields.append(result_stamp(self.engine))
        text = json.dumps(fields, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:20]
