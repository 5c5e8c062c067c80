"""Design objectives over the unit cube: quasi-static (GII or another index) and rollout-based (success rate).

Both are batch objectives for :mod:`scoop_gym.agents.design.optimizers`: ``f(U) -> (scores,
feasible)`` with ``U`` (n, 6) in ``[0, 1]^6`` mapped by :func:`scoop_gym.design.space.from_unit_cube`.
"""

from __future__ import annotations

import numpy as np

from scoop_gym.design.space import from_unit_cube, scoop_of
from scoop_gym.grasp.quality import DEFAULT_QUALITY
from scoop_gym.grasp.topgrasp import NOMINAL_GAP, TopGraspEvaluator
from scoop_gym.objects import ObjectSpec
from scoop_gym.sim import DEFAULT_ENGINE
from scoop_gym.trials import pair_success_rate

OBJECTIVES = ("gii", "rollout")


class QuasiStaticObjective:
    """``quality + 1/(1 + Δγ)`` of :class:`~scoop_gym.grasp.topgrasp.TopGraspEvaluator` (SPEC §2).

    Args:
        hand: hand name.
        obj: the object.
        wall_angle: γc in the object's frame, rad.
        gap: object-to-wall distance, m.
        quality: the index (``"gii"``, ``"min_singular_value"``, ``"ferrari_canny"``, ``"force_margin"``).
    """

    def __init__(self, hand: str, obj: ObjectSpec, wall_angle: float, gap: float = NOMINAL_GAP,
                 quality: str = DEFAULT_QUALITY):
        self.evaluator = TopGraspEvaluator(hand, obj, wall_angle, gap, quality=quality)

    def __call__(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.evaluator.evaluate_batch(from_unit_cube(U))


class RolloutObjective:
    """Success rate of ``trials`` scripted ScoopGrasp-v0 trials of each design (SPEC §5).

    The trials replay the object–wall pair (object yaw 0, wall at γc) with the env's
    randomization; trial ``k`` is seeded ``seed + k``, the same for every design, so designs
    are compared on the same scenes (common random numbers). γh does not enter: the
    controller always turns the hand so that the plate is parallel to the wall. Every design
    is feasible (it is simply tried).

    Args:
        hand: hand name.
        obj: the object.
        wall_angle: γc in the object's frame, rad.
        trials: dynamic trials per design.
        seed: seed of trial 0.
        engine: the physics engine of the trials (default PyBullet, the design card's).
    """

    def __init__(self, hand: str, obj: ObjectSpec, wall_angle: float, trials: int = 3, seed: int = 0,
                 engine: str = DEFAULT_ENGINE):
        if trials < 1:
            raise ValueError(f"rollout trials must be >= 1, got {trials}")
        self.hand, self.obj, self.wall_angle = hand, obj, float(wall_angle)
        self.trials, self.seed, self.engine = int(trials), int(seed), engine

    def success_rate(self, x: np.ndarray) -> float:
        """Fraction of successful trials of the design vector ``x`` (SI)."""
        return pair_success_rate(self.hand, scoop_of(x), self.obj, self.wall_angle, self.trials, self.seed,
                                 engine=self.engine)

    def __call__(self, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        X = from_unit_cube(U)
        scores = np.array([self.success_rate(x) for x in np.atleast_2d(X)])
        return scores, np.ones(len(scores), dtype=bool)
