"""The design agent consuming rollout data: the optimizer's best candidates re-ranked by scripted trials
(agents/design/rerank.py, ``scoop-gym design --rerank``, the leaderboard's ``ga-rerank`` row)."""

from __future__ import annotations

import numpy as np
import pytest
from scoop_gym.agents.design.rerank import CandidateRecorder, trial_seed
from scoop_gym.agents.design.runner import DesignSettings, design_pair, make_pairs

from scoop_gym.objects import get_object


def test_the_recorder_keeps_the_best_distinct_feasible_points():
    def objective(U):
        return U[:, 0].copy(), U[:, 1] > 0.5

    rec = CandidateRecorder(objective)
    rec(np.array([[0.9, 0.1], [0.8, 0.9], [0.3, 0.7]]))
    rec(np.array([[0.8, 0.9], [0.5, 0.6]]))  # a point seen before counts once
    assert [(u.tolist(), s) for u, s in rec.best(2)] == [([0.8, 0.9], 0.8), ([0.5, 0.6], 0.5)]  # 0.9: infeasible
    assert len(rec.best(10)) == 3 and CandidateRecorder(objective).best(3) == []


def test_design_time_trials_are_seeded_apart_from_the_leaderboards_evaluation():
    assert trial_seed(0, 0) == 1_000_000 and trial_seed(4, 99) == 5_099_000
    # The leaderboard's seeds 0-4, its 100 pairs and up to 1000 trials each: below its evaluation's seeds (seed 100).
    assert trial_seed(4, 99) + 999 < 100 * 100_000


@pytest.mark.parametrize("bad, match", [({"rerank": -1}, "rerank must be >= 0"),
                                        ({"rerank": 2, "objective": "rollout"}, "objective 'gii'"),
                                        ({"rerank": 2, "rerank_trials": 0}, "rerank_trials must be >= 1"),
                                        ({"rerank": 2, "rerank_engine": "bullet3"}, "engine")])
def test_bad_rerank_settings_are_refused(bad, match):
    with pytest.raises(ValueError, match=match):
        DesignSettings(hand="ssg", **bad).check()


def test_a_reranked_design_is_the_candidate_that_grasps_most_often():
    pytest.importorskip("mujoco")
    [pair] = make_pairs([get_object("tea_box")], orientations=1, seed=0)
    common = dict(hand="ssg", population=12, stall_generations=1, seed=0)
    plain = design_pair(DesignSettings(**common), pair)
    reranked = design_pair(DesignSettings(**common, rerank=3, rerank_trials=1), pair)
    # The optimizer ran the same search; only the pick differs.
    assert (reranked["evaluations"], reranked["generations"]) == (plain["evaluations"], plain["generations"])
    assert "rerank_rates" not in plain and plain["feasible"]
    rates = reranked["rerank_rates"]
    assert len(rates) == 3 and reranked["rerank_trials_run"] == 3
    assert reranked["rerank_pick"] == int(np.argmax(rates))  # the first of equals: the higher quasi-static score
    assert reranked["objective"] <= plain["objective"]  # the GA's winner scores highest on its own objective
    if reranked["rerank_pick"] == 0:
        assert [reranked[k] for k in ("dx", "dy", "length")] == [plain[k] for k in ("dx", "dy", "length")]
