"""Exp 1-3 against hand-computed figures on tiny datasets, and the no-scoop pose search."""

from __future__ import annotations

import numpy as np
import pytest
from fake_datasets import write_dataset
from scoop_gym.agents.experiments import experiments as ex
from scoop_gym.agents.experiments.no_scoop import PoseSearchSettings, candidate_poses, optimize_pose, pose_trials
from scoop_gym.agents.selector.data import load_dataset

from scoop_gym.control.pose_grasp import HandPose, grasp_centre, hand_footprint, hand_rotation_w, pose_for_object_at
from scoop_gym.hands import get_hand
from scoop_gym.objects import get_object
from scoop_gym.trials import read_log


def _dataset(folder, hand, scoops, scenes, trials):
    """A loaded dataset: scenes = [(object, successes per scoop)], one empty grid each."""
    return load_dataset(write_dataset(folder, scoops, scenes, trials, hand=hand))


@pytest.fixture
def ssg(tmp_path, monkeypatch):
    scenes = [("novel_sphere", [5, 5]), ("novel_sphere", [5, 5]), ("novel_cylinder", [1, 4]),
              ("novel_cylinder", [2, 5]), ("novel_box", [3, 0]), ("novel_box", [2, 1]), ("glue_stick", [0, 0])]
    test = _dataset(tmp_path / "novel", "ssg", ["1C", "OS"], scenes, trials=5)
    train = _dataset(tmp_path / "train", "ssg", ["1C", "OS"], [("drink_can", [1, 0])], trials=5)
    # A "CNN" that prefers OS except on boxes (the order of load_dataset: sorted by key).
    keys = sorted(f"{o}#{i}" for i, (o, _) in enumerate(scenes))
    pred = np.array([[0.9, 0.2] if k.startswith("novel_box") else [0.3, 0.6] for k in keys])
    monkeypatch.setattr("scoop_gym.agents.selector.predict.predict", lambda model, X: pred)
    return train, test, tmp_path / "novel"


def test_exp1_measured_beside_predicted(ssg):
    train, test, folder = ssg
    r = ex.exp1(None, train, test, folder)
    box, cyl, ball = (r["per_object"][n] for n in ("novel_box", "novel_cylinder", "novel_sphere"))
    assert box["measured"]["1C"]["successes"] == 5 and box["measured"]["1C"]["trials"] == 10
    assert box["measured"]["1C"]["ci95"] == pytest.approx([0.2366, 0.7634], abs=1e-4)  # Wilson 95 % of 5/10
    assert box["top_pick"] == "1C" and box["top_pick_succeeds_most"]  # 5/10 against 1/10
    assert cyl["top_pick"] == "OS" and cyl["top_pick_succeeds_most"]  # 9/10 against 3/10
    assert ball["best_measured"] == ["1C", "OS"] and r["top_pick_succeeds_most"] == "3/3"
    few = _dataset(folder.parent / "few", "ssg", ["1C", "OS"],
                   [("novel_sphere", [1, 1]), ("novel_cylinder", [1, 1]), ("novel_box", [1, 1])], trials=5)
    with pytest.raises(ValueError, match=">= 10 trials"):  # one scene of 5 trials per object
        ex.exp1(None, train, few, folder.parent / "few")
    out = ex.write(r, folder / "exp1")
    assert "| novel_box | 50% [" in out.read_text() and (folder / "exp1" / "result.png").read_bytes()[:4] == b"\x89PNG"


def test_exp2_selected_against_the_original_scoop(ssg):
    train, test, folder = ssg
    r = ex.exp2(None, train, test, folder, model_scoops=["1C", "OS"])
    # Picks: 1C on the two box scenes, OS elsewhere -> 3 + 2 (box) + 10 (sphere) + 9 (cylinder) + 0 successes.
    assert r["overall"]["selected"]["successes"] == 5 + 10 + 9 + 0 and r["overall"]["selected"]["trials"] == 35
    assert r["overall"]["reference"]["successes"] == 1 + 10 + 9 + 0
    assert r["per_object"]["novel_box"]["selected"]["successes"] == 5
    assert r["per_object"]["novel_box"]["picks"] == {"1C": 2, "OS": 0}
    assert "**Overall: selected 69% [" in ex.versus_report(r)
    with pytest.raises(ValueError, match="reference"):
        ex.exp2(None, train, test, folder, reference="1A")
    with pytest.raises(ValueError, match="predicts"):
        ex.exp2(None, train, test, folder, model_scoops=["1A", "OS"])


def test_pose_candidates_are_seeded_and_start_centred():
    obj, hand = get_object("foam_ball"), get_hand("softhand")
    (a, _), (b, _) = candidate_poses(hand, obj, 6, seed=0), candidate_poses(hand, obj, 6, seed=0)
    centre = grasp_centre(hand)
    assert a == b and a[:2] == [pose_for_object_at(centre, 0.0, 0.0), pose_for_object_at(centre, 0.0, np.pi / 2)]
    assert candidate_poses(hand, obj, 6, seed=1)[0][2:] != a[2:]
    # Screening: only poses the test accepts come back, and the rejected draws are counted.
    kept, rejected = candidate_poses(hand, obj, 6, seed=0, accept=lambda pose: pose.x < -0.01)
    assert len(kept) == 6 and all(p.x < -0.01 for p in kept) and rejected >= 2  # the centred poses too


def test_pose_for_object_at_puts_the_object_there():
    pose = pose_for_object_at((-0.10, 0.02), 0.01, 0.7)
    centre = np.array([0.3, -0.2, 0.0])
    in_hand = hand_rotation_w(pose.yaw).T @ (centre - pose.target_w(centre, 0.05))
    # The palm 10 mm above the 50 mm object's top: 60 mm above the centre given at z = 0 (z_H points down).
    assert in_hand == pytest.approx([-0.10, 0.02, 0.06]) and pose.z == 0.01


def test_the_softhands_grasp_centre_lies_under_its_fingers():
    # Fingertips and thumb tip meet about 71 mm from {H} toward the fingers, midway across the palm; the SSG's
    # two fingertips close on the finger side, about 65 mm from {H} (physics version 5: they stop short of the plate).
    x, y = grasp_centre(get_hand("softhand"))
    assert -0.080 < x < -0.064 and abs(y) < 0.01  # beyond the finger bases (−64 … −71 mm)
    x, y = grasp_centre(get_hand("ssg"))
    assert -0.08 < x < 0.0 and abs(y) < 1e-9


def test_pose_candidates_put_the_object_anywhere_under_the_open_hand():
    # The SoftHand's fingers span 64–154 mm from {H}: the draws must reach under them, not only under the palm.
    hand = get_hand("softhand")
    (x_lo, x_hi), (y_lo, y_hi) = hand_footprint(hand)
    assert x_lo < -0.15 and x_hi == pytest.approx(0.030) and y_hi > 0.10  # fingertips, heel, open thumb
    poses, _ = candidate_poses(hand, get_object("foam_ball"), 200, seed=0)
    under = np.array([(hand_rotation_w(p.yaw).T @ -np.array([p.x, p.y, 0.0]))[:2] for p in poses[2:]])
    assert np.all((under >= [x_lo, y_lo]) & (under <= [x_hi, y_hi]))
    assert np.mean(under[:, 0] < -0.064) > 0.4  # beyond the finger bases


def test_exp3_optimizes_a_pose_and_resumes(tmp_path, monkeypatch):
    test = _dataset(tmp_path / "novel", "softhand", ["2A", "2B"], [("foam_ball", [1, 0])], trials=1)
    train = _dataset(tmp_path / "train", "softhand", ["2A", "2B"], [("drink_can", [1, 0])], trials=1)
    monkeypatch.setattr("scoop_gym.agents.selector.predict.predict", lambda model, X: np.array([[0.8, 0.1]]))
    search = PoseSearchSettings(scenes=1, candidates=2, trials=1, finalists=1, extra_trials=1)
    out = tmp_path / "exp3"
    r = ex.exp3(None, train, test, tmp_path / "novel", out, search=search)
    assert r["reference"].startswith("no scoop") and r["overall"]["selected"]["successes"] == 1
    pose = r["poses"]["foam_ball"]
    assert pose["trials"] == 2 and pose["candidates"] == 2  # the finalist got its extra trial
    log = read_log(out / "no-scoop.trials.jsonl")
    assert len(log) == 1 and r["overall"]["reference"]["trials"] == 1
    # Resuming runs nothing: the poses and the test trial are read back.
    monkeypatch.setattr("scoop_gym.agents.experiments.no_scoop.run_specs",
                        lambda *a, **k: pytest.fail("the pose search ran again"))
    monkeypatch.setattr("scoop_gym.trials.run.run_one", lambda spec: pytest.fail("a logged trial ran again"))
    assert ex.exp3(None, train, test, tmp_path / "novel", out, search=search) == r
    assert "No-scoop hand poses" in ex.versus_report(r)


def test_pose_search_gap_is_checked_and_reaches_the_trials():
    with pytest.raises(ValueError, match="gap"):
        PoseSearchSettings(gap=0.2).check()
    scene = {"object": "foam_ball", "seed": 3, "wall_angle": 0.5, "object_yaw": 0.0}
    pose = HandPose(0.0, 0.0, 0.0, 0.0)
    [a] = pose_trials("softhand", {"foam_ball": pose}, [scene], {"foam_ball": get_object("foam_ball")}, trials=1)
    [b] = pose_trials("softhand", {"foam_ball": pose}, [scene], {"foam_ball": get_object("foam_ball")}, trials=1,
                      gap=0.05)
    assert a.gap is None and b.gap == 0.05 and a.key() != b.key()


def test_pose_search_discards_poses_in_the_wall(monkeypatch):
    # Past the screening (patched out), a candidate 15 cm toward the wall from the box centre meets the wall in
    # its trial: discarded.
    from scoop_gym.agents.experiments import no_scoop

    from scoop_gym.control.pose_grasp import HandPose

    monkeypatch.setattr(no_scoop, "candidate_poses",
                        lambda spec, obj, count, seed, accept=None: ([HandPose(0.15, 0.0, 0.0, 0.0),
                                                                HandPose(-0.02, 0.0, 0.01, 0.0)], 0))
    [res] = optimize_pose("softhand", [get_object("large_box")],
                          PoseSearchSettings(scenes=1, candidates=2, trials=1, finalists=2, extra_trials=0))
    assert res.discarded == 1 and res.pose == HandPose(-0.02, 0.0, 0.01, 0.0)
