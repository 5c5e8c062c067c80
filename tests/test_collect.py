"""The selector's data: entries, labels, augmentation, the file format, resuming."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scoop_gym.agents.selector.collect import CollectSettings, augmented_grids, collect, make_entries
from scoop_gym.agents.selector.data import ENTRIES_FILE, load_dataset, pack_grid, read_entries, unpack_grid

from scoop_gym.objects import resolve_objects


def test_pack_round_trip():
    grid = (np.random.default_rng(0).random((32, 32, 32)) < 0.1).astype(np.uint8)
    np.testing.assert_array_equal(unpack_grid(pack_grid(grid), 32), grid)
    with pytest.raises(ValueError, match="cells"):
        unpack_grid(pack_grid(grid[:4]), 32)


def test_entries_are_seeded_per_object():
    objects = resolve_objects("drink_can,tea_box")
    entries = make_entries(objects, 3, seed=2)
    assert [e.key for e in entries] == ["drink_can#0", "drink_can#1", "drink_can#2", "tea_box#0", "tea_box#1",
                                        "tea_box#2"]
    assert all(0 <= e.wall_angle < 2 * math.pi and 0 <= e.object_yaw < 2 * math.pi for e in entries)
    alone = make_entries(resolve_objects("tea_box"), 3, seed=2)
    assert [(e.wall_angle, e.seed) for e in alone] == [(e.wall_angle, e.seed) for e in entries[3:]]


def test_collect_labels_every_scoop_and_resumes(tmp_path):
    settings = CollectSettings(hand="softhand", scoops="none,2C", objects="tea_box,foam_ball",
                               entries_per_object=1, trials=2, augment=1)
    assert collect(settings, tmp_path, workers=1) == 2
    rows = read_entries(tmp_path / ENTRIES_FILE)
    assert {r["object"] for r in rows} == {"tea_box", "foam_ball"}
    box = next(r for r in rows if r["object"] == "tea_box")
    # Without a scoop the SoftHand never holds the tea box; with 2C it does (docs/results.md), here on 1 of this
    # scene's 2 randomized trials.
    assert box["successes"] == [0, 1]
    data = load_dataset(tmp_path)
    assert data.X.shape == (4, 1, 32, 32, 32) and data.Y.shape == (4, 2)
    assert data.scoops == ["none", "2C"] and data.hand == "softhand"
    assert data.groups.tolist() == [0, 0, 1, 1] and data.augmented.tolist() == [False, True, False, True]
    assert set(np.unique(data.X)) <= {0.0, 1.0} and np.all((data.Y >= 0) & (data.Y <= 1))
    size = (tmp_path / ENTRIES_FILE).stat().st_size
    assert collect(settings, tmp_path, workers=1) == 2  # resumed: nothing measured again
    assert (tmp_path / ENTRIES_FILE).stat().st_size == size
    with pytest.raises(ValueError, match="other settings"):
        collect(CollectSettings(hand="softhand", scoops="none", objects="tea_box", entries_per_object=1,
                                trials=2, augment=1), tmp_path)


def test_augmented_grids_move_the_scene_a_little():
    import gymnasium as gym

    env = gym.make("ScoopGrasp-v0", hand="ssg", object="tea_box", wall_angle=0.3, obs_mode="voxel")
    try:
        obs, _ = env.reset(seed=1)
        view = env.unwrapped.last_view
    finally:
        env.close()
    np.testing.assert_array_equal(view.grid, obs["voxels"][0])
    copies = augmented_grids(view, 3, np.random.default_rng(0))
    base = view.grid.astype(bool)
    for grid in copies:
        g = grid.astype(bool)
        assert not np.array_equal(g, base)
        assert 0.7 < g.sum() / base.sum() < 1.3  # the same scene, turned and shifted slightly
        iou = (g & base).sum() / (g | base).sum()
        assert 0.2 < iou < 1.0


def test_collect_train_select_from_the_command_line(tmp_path, capsys):
    import json

    from scoop_gym.agents.selector.train import load_checkpoint

    from scoop_gym.cli import main

    data, model = tmp_path / "data", tmp_path / "selector.pt"
    assert main(["collect", "--hand", "ssg", "--scoops", "OS,1A", "--objects", "drink_can,large_box",
                 "--entries", "2", "--trials", "1", "--augment", "1", "--workers", "1", "--out", str(data)]) == 0
    labels = json.loads((data / "labels.json").read_text())  # the label summary collect writes beside the data
    assert labels["scenes"] == 4 and labels["scoops"] == ["OS", "1A"] and labels["trials_per_scoop"] == 1
    assert main(["train-selector", str(data), "--out", str(model), "--epochs", "3", "--batch-size", "4"]) == 0
    _, meta = load_checkpoint(model)  # weights_only=True inside
    assert meta["hand"] == "ssg" and meta["scoop_names"] == ["OS", "1A"] and meta["scenes"] == 4
    assert model.with_suffix(".png").read_bytes()[:4] == b"\x89PNG"
    out = tmp_path / "select.json"
    assert main(["select", "--model", str(model), "--objects", "tea_box", "--scenes", "2", "--out", str(out)]) == 0
    rows = json.loads(out.read_text())
    assert [r["object"] for r in rows] == ["tea_box", "tea_box"]
    for r in rows:
        assert r["selected"] in ("OS", "1A") and set(r["predicted"]) == {"OS", "1A"}
        assert r["predicted"][r["selected"]] == max(r["predicted"].values())
        assert all(0.0 <= v <= 1.0 for v in r["predicted"].values())
    assert "tea_box#0" in capsys.readouterr().out
    assert main(["select", "--model", str(model), "--objects", "tea_box", "--hand", "softhand"]) == 2


def test_dataset_order_does_not_depend_on_the_order_entries_finished(tmp_path):
    settings = CollectSettings(hand="ssg", scoops="OS", objects="tea_box,foam_ball", entries_per_object=2,
                               trials=1, augment=0)
    collect(settings, tmp_path / "a", workers=1)
    lines = (tmp_path / "a" / ENTRIES_FILE).read_text().splitlines()
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "dataset.json").write_text((tmp_path / "a" / "dataset.json").read_text())
    (tmp_path / "b" / ENTRIES_FILE).write_text("\n".join(reversed(lines)) + "\n")  # as a pool might finish
    a, b = load_dataset(tmp_path / "a"), load_dataset(tmp_path / "b")
    np.testing.assert_array_equal(a.X, b.X)
    np.testing.assert_array_equal(a.objects, b.objects)


def test_label_summary_counts_ties_and_single_best_scoops(tmp_path):
    from fake_datasets import write_dataset
    from scoop_gym.agents.selector.data import label_report, label_summary

    folder = write_dataset(tmp_path / "d", ["A", "B", "C"], [("x", [3, 3, 3]), ("y", [0, 2, 1]), ("z", [1, 2, 2]),
                                                              ("w", [3, 0, 0])], trials=3)
    s = label_summary(folder)
    assert s["scenes"] == 4 and s["scenes_all_equal"] == 1 and s["scenes_single_best"] == 2  # y (B) and w (A)
    assert s["single_best"] == {"A": 1, "B": 1, "C": 0}
    assert s["mean_success"] == {"A": 7 / 12, "B": 7 / 12, "C": 6 / 12}
    assert "| scenes with a single best scoop | 2 (A 1, B 1) |" in label_report(s)
