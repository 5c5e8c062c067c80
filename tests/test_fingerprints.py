"""Rollouts equal, bit for bit, those behind the published tables (on the machine they were recorded on).

Every figure in docs/ comes from ScoopGrasp-v0 rollouts: a change that alters a single observation
shifts them. This test replays a fifth of the recorded episodes (docs/fingerprints/rollouts.json,
scripts/rollout_fingerprint.py) and compares their hashes, for the current physics and for physics
version 1, behind the figures measured before version 2 (docs/fingerprints/rollouts-v1.json).
Fingerprints do not carry across CPUs or numpy/PyBullet versions, so elsewhere the test is skipped;
after a deliberate physics change, rerun the studies and record new fingerprints.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import scoop_gym.trials as trials
from scoop_gym.objects import get_object
from scoop_gym.sim.bullet import PHYSICS_V1
from scoop_gym.validation import (
    PHYSICS_VERSION,
    fingerprint_cases,
    fingerprint_key,
    fingerprint_machine,
    rollout_fingerprints,
)

FINGERPRINTS = Path(__file__).resolve().parents[1] / "docs" / "fingerprints"
RECORDED = FINGERPRINTS / "rollouts.json"
RECORDED_V1 = FINGERPRINTS / "rollouts-v1.json"


def test_the_recorded_fingerprints_are_of_this_physics_version():
    # A deliberate physics change bumps PHYSICS_VERSION and records new fingerprints in the same commit.
    assert json.loads(RECORDED.read_text())["physics_version"] == PHYSICS_VERSION


def test_trial_logs_of_physics_version_1_are_run_again_not_reused():
    # The key this trial had under version 1 (the logs written then): a resume at version 2 must not match it.
    spec = trials.TrialSpec("ssg", "OS", None, get_object("tea_box"), 3, 0.4, None)
    assert PHYSICS_VERSION >= 2 and spec.key() != "f1b7d2d319521a06e186"


@pytest.mark.parametrize(("recorded_file", "version", "solver"), [(RECORDED, PHYSICS_VERSION, None),
                                                                  (RECORDED_V1, 1, PHYSICS_V1)],
                         ids=["current", "v1"])
def test_rollouts_match_the_recorded_fingerprints(recorded_file, version, solver):
    recorded = json.loads(recorded_file.read_text())
    assert recorded["physics_version"] == version
    if recorded["machine"] != fingerprint_machine():
        pytest.skip(f"fingerprints recorded on {recorded['machine']}, this is {fingerprint_machine()}")
    # Seed 0 of every object, with the hands' reference scoops and without one: 20 of the 100 episodes.
    cases = [c for c in fingerprint_cases() if c[1] in ("OS", "2B", None) and c[3] % 100 == 0]
    assert len(cases) == 20
    now = rollout_fingerprints(cases, solver=solver)
    expected = {fingerprint_key(*c): recorded["episodes"][fingerprint_key(*c)] for c in cases}
    assert now == expected


def test_physics_versions_differ():
    # The two recorded sets are of different physics: were they equal, the v1 test above would prove nothing.
    current = json.loads(RECORDED.read_text())["episodes"]
    v1 = json.loads(RECORDED_V1.read_text())["episodes"]
    assert current.keys() == v1.keys()
    assert sum(current[k][0] != v1[k][0] for k in current) == len(current)
