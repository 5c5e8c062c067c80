"""Rollouts equal, bit for bit, those behind the published tables, where they were recorded; elsewhere, closely.

Every figure in docs/ comes from ScoopGrasp-v0 rollouts: a change that alters a single observation
shifts them. This test replays a fifth of the recorded episodes (docs/fingerprints/rollouts.json,
scripts/rollout_fingerprint.py). Those of physics version 3 (docs/fingerprints/rollouts-v3.json), behind the
figures measured before version 4, are kept to show that the tolerance below tells physics versions apart; they
replay at commit 3957bcc, whose drives and SoftHand geometry version 4 changed. Both files say where they were taken
(``machine``: CPU model with its family and model numbers, Python, the dependency set, which is the lock's):
rollouts.json on an AMD EPYC of family 26, model 2 with 2 cores, CPython 3.11.7, installed from
requirements.lock, with OpenBLAS's Haswell kernels (``OPENBLAS_CORETYPE``; ``blas`` in the machine record);
rollouts-v3.json on an earlier machine whose CPU reported only "AMD EPYC". Where a file was
taken the replay must be bit-identical. On another CPU or dependency set, rollouts round differently; the replay
must then stay within :data:`scoop_gym.validation.FINGERPRINT_TOLERANCE` (a physics change does not) and the drift
is reported as a warning, never skipped. After a deliberate physics change, rerun the studies and record new
fingerprints.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import scoop_gym.trials as trials
from scoop_gym.objects import get_object
from scoop_gym.provenance import lock_id
from scoop_gym.validation import (
    PHYSICS_VERSION,
    determinism_check,
    fingerprint_cases,
    fingerprint_drift,
    fingerprint_key,
    fingerprint_machine,
    rollout_fingerprints,
)

FINGERPRINTS = Path(__file__).resolve().parents[1] / "docs" / "fingerprints"
RECORDED = FINGERPRINTS / "rollouts.json"
RECORDED_V3 = FINGERPRINTS / "rollouts-v3.json"
RECORDED_MUJOCO = FINGERPRINTS / "rollouts-mujoco.json"  # the same episodes on the MuJoCo engine


def test_the_recorded_fingerprints_are_of_this_physics_version():
    # A deliberate physics change bumps PHYSICS_VERSION and records new fingerprints in the same commit.
    assert json.loads(RECORDED.read_text())["physics_version"] == PHYSICS_VERSION


def test_trial_logs_of_physics_version_1_are_run_again_not_reused():
    # The key this trial had under version 1 (the logs written then): a resume at version 2 must not match it.
    spec = trials.TrialSpec("ssg", "OS", None, get_object("tea_box"), 3, 0.4, None)
    assert PHYSICS_VERSION >= 2 and spec.key() != "f1b7d2d319521a06e186"


def _tested_cases() -> list[tuple]:
    # Seed 0 of every object, with the hands' reference scoops and without one: 20 of the 100 episodes.
    cases = [c for c in fingerprint_cases() if c[1] in ("OS", "2B", None) and c[3] % 100 == 0]
    assert len(cases) == 20
    return cases


def test_rollouts_match_the_recorded_fingerprints():
    r = determinism_check(RECORDED, _tested_cases())
    if r["same_machine"]:  # where they were recorded: bit for bit
        assert r["drift"].identical == r["drift"].episodes == 20, r["drift"].summary()
        return
    assert r["passed"], f"rollouts moved beyond another machine's rounding: {r['drift'].summary()}"
    warnings.warn(f"fingerprints recorded on {r['recorded_on']}, this is {r['here']}: {r['drift'].summary()}",
                  stacklevel=1)


def test_mujoco_rollouts_match_their_recorded_fingerprints():
    # The file says its engine: the replay runs there. A change to the MuJoCo port bumps MUJOCO_MODEL_VERSION and
    # records this file again.
    from scoop_gym.sim.settings import MUJOCO_MODEL_VERSION

    stored = json.loads(RECORDED_MUJOCO.read_text())
    assert stored["engine"] == "mujoco" and stored["mujoco_model_version"] == MUJOCO_MODEL_VERSION
    r = determinism_check(RECORDED_MUJOCO, _tested_cases())
    if r["same_machine"]:
        assert r["drift"].identical == r["drift"].episodes == 20, r["drift"].summary()
        return
    assert r["passed"], f"MuJoCo rollouts moved beyond another machine's rounding: {r['drift'].summary()}"
    warnings.warn(f"MuJoCo fingerprints recorded on {r['recorded_on']}, this is {r['here']}: "
                  f"{r['drift'].summary()}", stacklevel=1)


def test_validate_reports_determinism_and_fails_on_a_changed_episode(tmp_path, capsys):
    from scoop_gym.cli import main

    case = ("ssg", "OS", "tea_box", 0)
    episodes = rollout_fingerprints([case])
    path = tmp_path / "fp.json"
    path.write_text(json.dumps({"machine": fingerprint_machine(), "physics_version": PHYSICS_VERSION,
                                "episodes": episodes}))
    assert main(["validate", "--what", "determinism", "--fingerprints", str(path)]) == 0
    assert "bit for bit): passed; 1 of 1 episodes bit-identical" in capsys.readouterr().out
    key = fingerprint_key(*case)
    changed = {key: [episodes[key][0], episodes[key][1] + 5, not episodes[key][2], "dropped"]}
    path.write_text(json.dumps({"machine": fingerprint_machine(), "physics_version": PHYSICS_VERSION,
                                "episodes": changed}))
    assert main(["validate", "--what", "determinism", "--fingerprints", str(path)]) == 1
    assert "FAILED; 0 of 1 episodes bit-identical; 1 changed outcome" in capsys.readouterr().out


def test_the_tolerance_tells_physics_versions_apart():
    # The check for other machines must still fail on a physics change: version 3 against version 4.
    keys = [fingerprint_key(*c) for c in _tested_cases()]
    current = json.loads(RECORDED.read_text())["episodes"]
    v3 = json.loads(RECORDED_V3.read_text())["episodes"]
    assert not fingerprint_drift({k: v3[k] for k in keys}, current).within_tolerance
    assert fingerprint_drift({k: current[k] for k in keys}, current).within_tolerance
    # One diverging episode, as a different CPU's rounding can cause, stays within it.
    diverged = {k: list(current[k]) for k in keys}
    diverged[keys[0]] = ["0" * 16, diverged[keys[0]][1] + 40, not diverged[keys[0]][2], "dropped"]
    assert fingerprint_drift(diverged, current).within_tolerance


def test_the_recorded_fingerprints_say_where_they_were_taken():
    # The current ones were taken from the lock; version 3's from the lock of their day (before MuJoCo joined it),
    # and before the machine record named numpy's BLAS kernels.
    for path in (RECORDED, RECORDED_MUJOCO, RECORDED_V3):
        recorded = json.loads(path.read_text())
        expected = set(fingerprint_machine()) - ({"blas"} if path == RECORDED_V3 else set())
        assert set(recorded["machine"]) == expected, path.name
        assert (recorded["lock"] == lock_id()) == (path != RECORDED_V3), path.name
    assert json.loads(RECORDED_V3.read_text())["physics_version"] == 3


def test_physics_versions_differ():
    # The two recorded sets are of different physics: were they equal, the tolerance test would prove nothing.
    current = json.loads(RECORDED.read_text())["episodes"]
    v3 = json.loads(RECORDED_V3.read_text())["episodes"]
    assert current.keys() == v3.keys()
    assert sum(current[k][0] != v3[k][0] for k in current) == len(current)
