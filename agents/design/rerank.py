"""The optimizer's best candidates re-ranked by dynamic trials: the design agent consuming rollout data.

The quasi-static objective ranks designs by a grasp index that predicts the dynamic outcome only in part
(docs/design.md measures its rank correlation with held-out dynamic success). The optimizer scores thousands of
candidates per pair; a few scripted trials of its best handful cost about as much as the optimization itself on
MuJoCo, and pick the candidate that grasps. :class:`CandidateRecorder` keeps every point the optimizer scores;
:func:`rerank` runs the trials (the same seeds for every candidate: common random numbers) and returns the winner,
the first of equals, which is the one with the higher quasi-static score.
"""

from __future__ import annotations

import numpy as np

TRIAL_SEED_BASE = 1_000_000
"""Seeds of the trials a design method runs while designing: ``TRIAL_SEED_BASE · (seed + 1) + 1000 · pair``
(:func:`trial_seed`). For the leaderboard's seeds 0-4 they stay below its evaluation trials (``eval_seed ·
100000 + ...``, 10,000,000 and up at its seed 100), so no method sees the trials it is scored on; from seed 9 on
they can meet them."""


def trial_seed(seed: int, pair_index: int) -> int:
    """The first trial seed of a pair's design-time trials for a run of ``seed``."""
    return TRIAL_SEED_BASE * (int(seed) + 1) + 1000 * int(pair_index)


class CandidateRecorder:
    """A batch objective (``scores, feasible = objective(U)``, points in the unit cube) that keeps every point it
    scores, with its score and feasibility."""

    def __init__(self, objective):
        self.objective, self.points, self.scores, self.feasible = objective, [], [], []

    def __call__(self, U: np.ndarray):
        scores, feasible = self.objective(U)
        self.points.append(np.array(U, dtype=float, ndmin=2))
        self.scores.append(np.asarray(scores, dtype=float))
        self.feasible.append(np.asarray(feasible, dtype=bool))
        return scores, feasible

    def best(self, k: int) -> list[tuple[np.ndarray, float]]:
        """The ``k`` highest-scoring distinct feasible points with their scores (fewer if fewer exist), best
        first; equal scores keep the order they were scored in."""
        if not self.points:
            return []
        U, scores, ok = np.concatenate(self.points), np.concatenate(self.scores), np.concatenate(self.feasible)
        order = [i for i in np.argsort(-scores, kind="stable") if ok[i]]
        picked: list[tuple[np.ndarray, float]] = []
        for i in order:
            if not any(np.array_equal(U[i], p) for p, _ in picked):
                picked.append((U[i], float(scores[i])))
            if len(picked) == k:
                break
        return picked


def rerank(hand: str, obj, wall_angle: float, candidates: list[np.ndarray], trials: int, seed: int,
           engine: str) -> tuple[int, list[float]]:
    """Score each candidate (unit cube) by the success rate of ``trials`` scripted trials on the pair (seeds
    ``seed + k``, the same for each) on ``engine``; returns the index of the best (the first of equals) and the
    rates."""
    from scoop_gym.design.space import from_unit_cube, scoop_of
    from scoop_gym.trials import pair_success_rate

    if not candidates:
        raise ValueError("rerank: no candidates")
    rates = [pair_success_rate(hand, scoop_of(from_unit_cube(u)), obj, wall_angle, int(trials), seed=int(seed),
                               engine=engine) for u in candidates]
    return int(np.argmax(rates)), rates
