"""Named design methods: the leaderboard measures the settings ``scoop-gym design --method`` runs."""

from __future__ import annotations

import json

import pytest
import yaml
from scoop_gym.agents.design.methods import DEFAULT_METHODS, METHODS, method_settings
from scoop_gym.agents.leaderboard.manifest import manifest_path

from scoop_gym.cli import main

# The manifest's settings keys of each design row -> DesignSettings fields.
ROW_KEYS = {"ga": {"population": "population", "stall_generations": "stall_generations", "tolerance": "tolerance"},
            "rollout-search": {"budget": "budget", "population": "population", "trials": "rollout_trials"},
            "ga-rerank": {"population": "population", "stall_generations": "stall_generations",
                          "tolerance": "tolerance", "candidates": "rerank", "trials": "rerank_trials"}}


def test_each_method_is_the_leaderboards_row_of_its_name():
    manifest = yaml.safe_load(manifest_path().read_text())
    rows = {r["id"]: r for r in manifest["tracks"]["design"]["rows"]}
    assert set(ROW_KEYS) == set(METHODS)
    for name, keys in ROW_KEYS.items():
        settings = method_settings("ssg", name)
        assert {field: getattr(settings, field) for field in keys.values()} == \
            {field: rows[name]["settings"][key] for key, field in keys.items()}, name
    # The leaderboard trains and scores on MuJoCo: the methods' trials run there too.
    assert manifest["protocol"]["engine"] == "mujoco"
    assert method_settings("ssg", "rollout-search").rollout_engine == "mujoco"
    assert method_settings("ssg", "ga-rerank").rerank_engine == "mujoco"


def test_method_settings_take_overrides_and_refuse_bad_names():
    assert set(DEFAULT_METHODS) == {"ssg", "softhand"} and set(DEFAULT_METHODS.values()) <= set(METHODS)
    s = method_settings("softhand", "rollout-search", budget=48, population=None, seed=3)
    assert (s.optimizer, s.objective, s.budget, s.population, s.seed) == ("random", "rollout", 48, 24, 3)
    assert method_settings("ssg").optimizer == METHODS[DEFAULT_METHODS["ssg"]]["optimizer"]
    with pytest.raises(ValueError, match="unknown design method"):
        method_settings("ssg", "anneal")
    with pytest.raises(ValueError, match="rerank"):  # re-ranking is for the quasi-static objective
        method_settings("ssg", "rollout-search", rerank=2)


def test_design_method_from_the_command_line(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["design", "--hand", "ssg", "--method", "rollout-search", "--objects", "drink_can",
                 "--orientations", "1", "--budget", "2", "--population", "2", "--rollout-trials", "1",
                 "--workers", "1", "--out", str(run)]) == 0
    stored = json.loads((run / "run.json").read_text())
    assert (stored["optimizer"], stored["objective"], stored["budget"], stored["rollout_trials"],
            stored["rollout_engine"]) == ("random", "rollout", 2, 1, "mujoco")
    [row] = [json.loads(line) for line in (run / "designs.jsonl").read_text().splitlines()]
    assert row["objective_kind"] == "rollout" and row["evaluations"] == 2 and 0.0 <= row["objective"] <= 1.0
    out = capsys.readouterr().out
    assert "design method rollout-search on ssg" in out and "median 2 designs tried" in out
    assert main(["design", "--hand", "ssg", "--method", "anneal", "--out", str(tmp_path / "x")]) == 2


def test_each_hands_default_is_the_committed_leaderboards_verdict():
    # docs/leaderboard/results.json's design rule names each hand's default (None: the GA stays); a hand whose
    # design rows are not on the board yet keeps the GA.
    from pathlib import Path

    results = json.loads((Path(__file__).parents[1] / "docs" / "leaderboard" / "results.json").read_text())
    verdicts = {v["hand"]: v["default"] or "ga" for v in results["design_verdict"]}
    assert verdicts, "the committed board has no design verdict"
    assert DEFAULT_METHODS == {hand: verdicts.get(hand, "ga") for hand in DEFAULT_METHODS}
