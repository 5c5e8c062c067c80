"""The resumable trial log: one reader, one rule for duplicates, and loud failure on rows it cannot read."""

from __future__ import annotations

import dataclasses
import json

import pytest

import scoop_gym.trials.log as trial_log
import scoop_gym.trials.run as trials
from scoop_gym.trials import TrialOutcome, read_log, run_trials


def _outcome(**change) -> dict:
    row = {"hand": "ssg", "scoop": "OS", "object": "tea_box", "seed": 0, "wall_angle": 0.4, "gap": 0.01,
           "success": True, "failure_reason": None, "steps": 90, "final_phase": "hold"}
    return {**row, **change}


def _write(path, *rows, tail: str = "") -> None:
    path.write_text("".join(json.dumps(r) + "\n" for r in rows) + tail)


def test_the_first_row_of_a_key_wins_and_a_torn_line_is_skipped(tmp_path):
    log = tmp_path / "t.jsonl"
    _write(log, {"key": "a", "outcome": _outcome(steps=1)}, {"key": "b", "outcome": _outcome(seed=1)},
           {"key": "a", "outcome": _outcome(steps=2)}, tail='{"key": "c", "outc')  # killed mid-write
    done = read_log(log)
    assert sorted(done) == ["a", "b"]
    assert done["a"] == TrialOutcome(**_outcome(steps=1))  # the same rule as every other resumable log
    assert read_log(tmp_path / "missing.jsonl") == {}


@pytest.mark.parametrize(("outcome", "match"), [(_outcome(grip_force=3.0), "unknown fields \\['grip_force'\\]"),
                                                ({k: v for k, v in _outcome().items() if k != "steps"},
                                                 "missing \\['steps'\\]"),
                                                (None, "no outcome")],
                         ids=["unknown-field", "missing-field", "no-outcome"])
def test_a_row_that_does_not_fit_trial_outcome_is_an_error_not_a_rerun(tmp_path, outcome, match):
    log = tmp_path / "t.jsonl"
    _write(log, {"key": "a", "outcome": _outcome()}, {"key": "b", "outcome": outcome})
    with pytest.raises(ValueError, match=match):
        read_log(log)


def test_a_resume_from_a_log_of_other_code_stops_before_running_anything(tmp_path, monkeypatch):
    monkeypatch.setattr(trials, "run_one", lambda spec: pytest.fail("a trial ran"))
    log = tmp_path / "t.jsonl"
    _write(log, {"key": "a", "outcome": _outcome(grip_force=3.0)})
    with pytest.raises(ValueError, match="TrialOutcome"):
        run_trials("ssg", "OS", "tea_box", trials=1, log=log)


def test_a_field_added_with_a_default_keeps_older_logs_readable(tmp_path, monkeypatch):
    # TrialOutcome grows a field: rows written before it get the default instead of being dropped and rerun.
    grown = dataclasses.make_dataclass("TrialOutcome", [("grip_force", float, dataclasses.field(default=0.0))],
                                       bases=(TrialOutcome,), frozen=True)
    monkeypatch.setattr(trial_log, "TrialOutcome", grown)
    log = tmp_path / "t.jsonl"
    _write(log, {"key": "a", "outcome": _outcome()})
    assert read_log(log)["a"].grip_force == 0.0
