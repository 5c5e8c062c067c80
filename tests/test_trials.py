"""Batch trials: worker-independent results and a log that resumes a killed run exactly."""

from __future__ import annotations

import json

import scoop_gym.trials.run as trials
from scoop_gym.trials import read_log, run_trials

ARGS = {"hand": "ssg", "scoops": "OS,none", "objects": "drink_can", "trials": 2, "seed": 3, "wall_angles": 0.4}


def test_results_do_not_depend_on_the_number_of_workers():
    serial = run_trials(**ARGS, workers=1)
    pooled = run_trials(**ARGS, workers=2)
    assert serial == pooled


def test_killed_run_resumes_without_losing_or_repeating_a_trial(tmp_path, monkeypatch):
    log = tmp_path / "trials.jsonl"
    full = run_trials(**ARGS, workers=1, log=log)
    lines = log.read_text().splitlines()
    assert len(lines) == 4
    # A kill after two trials, in the middle of writing the third line.
    log.write_text("\n".join(lines[:2]) + "\n" + lines[2][: len(lines[2]) // 2])
    calls = []
    real = trials.run_one
    monkeypatch.setattr(trials, "run_one", lambda spec: calls.append(spec.key()) or real(spec))
    resumed = run_trials(**ARGS, workers=1, log=log)
    assert resumed == full
    assert len(calls) == 2  # only the two unfinished trials ran again
    keys = [json.loads(line)["key"] for line in log.read_text().splitlines() if line.strip().endswith("}}")]
    assert len(set(keys)) == 4 and len(read_log(log)) == 4
