"""Rollouts equal, bit for bit, those behind the published tables (on the machine they were recorded on).

Every figure in docs/ comes from ScoopGrasp-v0 rollouts: a change that alters a single observation
shifts them. This test replays a fifth of the recorded episodes (docs/fingerprints/rollouts.json,
scripts/rollout_fingerprint.py) and compares their hashes. Fingerprints do not carry across CPUs or
numpy/PyBullet versions, so elsewhere the test is skipped; after a deliberate physics change,
rerun the studies and record new fingerprints.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from scoop_gym.validation import fingerprint_cases, fingerprint_key, fingerprint_machine, rollout_fingerprints

RECORDED = Path(__file__).resolve().parents[1] / "docs" / "fingerprints" / "rollouts.json"


def test_rollouts_match_the_recorded_fingerprints():
    recorded = json.loads(RECORDED.read_text())
    if recorded["machine"] != fingerprint_machine():
        pytest.skip(f"fingerprints recorded on {recorded['machine']}, this is {fingerprint_machine()}")
    # Seed 0 of every object, with the hands' reference scoops and without one: 20 of the 100 episodes.
    cases = [c for c in fingerprint_cases() if c[1] in ("OS", "2B", None) and c[3] % 100 == 0]
    assert len(cases) == 20
    now = rollout_fingerprints(cases)
    expected = {fingerprint_key(*c): recorded["episodes"][fingerprint_key(*c)] for c in cases}
    assert now == expected
