"""The learning benchmark (scoop_gym.agents.leaderboard): its statistics on known inputs, the manifest's plan and
its errors, and a --quick run end to end (SSG, MuJoCo with a PyBullet column): results, page, resume, lock."""

from __future__ import annotations

import importlib.util
import json
import statistics

import numpy as np
import pytest
import scipy.stats
from scoop_gym.agents.leaderboard import stats

from scoop_gym.jsonl import read_jsonl

needs_rl = pytest.mark.skipif(importlib.util.find_spec("stable_baselines3") is None,
                              reason="needs the rl extra (stable-baselines3)")

# -- statistics (rliable's definitions) ----------------------------------------------------------------------


def test_iqm_is_the_25_percent_trimmed_mean():
    assert stats.iqm(np.arange(1, 9)) == pytest.approx(4.5)  # 1..8: the mean of 3..6
    assert stats.iqm([5, 1, 4, 2, 3]) == pytest.approx(3.0)  # int(1.25) = 1 cut from each end: mean of 2, 3, 4
    assert stats.iqm([0.0, 1.0]) == pytest.approx(0.5)  # int(0.5) = 0: nothing cut
    assert stats.iqm([[1, 10], [2, 20], [3, 30], [4, 40]]) == pytest.approx(np.mean([3, 4, 10, 20]))  # pooled
    rng = np.random.default_rng(0)
    for shape in ((5,), (7, 1), (5, 3), (10, 4), (3, 3)):
        x = rng.random(shape)
        assert stats.iqm(x) == pytest.approx(scipy.stats.trim_mean(x, 0.25, axis=None))


def test_aggregate_mean_is_the_mean_of_task_means():
    assert stats.aggregate_mean([[0.0, 1.0], [1.0, 1.0]]) == pytest.approx(0.75)
    assert stats.aggregate_mean([0.2, 0.4]) == pytest.approx(0.3)


def test_probability_of_improvement_counts_ties_half():
    assert stats.probability_of_improvement([1, 2, 3], [2]) == pytest.approx(0.5)  # (0 + ½ + 1) / 3
    assert stats.probability_of_improvement([2, 3], [1, 2]) == pytest.approx(3.5 / 4)
    assert stats.probability_of_improvement([0.3, 0.7], [0.3, 0.7]) == pytest.approx(0.5)
    assert stats.probability_of_improvement([1, 1], [0, 0, 0]) == 1.0
    # Two tasks: the mean of each task's probability.
    assert stats.probability_of_improvement([[1, 0], [1, 0]], [[0, 0], [0, 0]]) == pytest.approx((1.0 + 0.5) / 2)
    rng = np.random.default_rng(1)
    x, y = rng.integers(0, 4, 6), rng.integers(0, 4, 5)  # many ties
    u = scipy.stats.mannwhitneyu(x, y, alternative="greater").statistic
    assert stats.probability_of_improvement(x, y) == pytest.approx(u / (len(x) * len(y)))
    with pytest.raises(ValueError, match="tasks"):
        stats.probability_of_improvement([[1, 2]], [[1, 2, 3]])


def test_stratified_bootstrap_intervals():
    assert stats.bootstrap_ci([0.4, 0.4, 0.4], "iqm", reps=500) == pytest.approx((0.4, 0.4))  # nothing to resample
    # Two runs: resampled means 0, ½, 1 with probabilities ¼, ½, ¼: the 95 % interval is [0, 1].
    assert stats.bootstrap_ci([0.0, 1.0], "mean", reps=4000) == (0.0, 1.0)
    # Runs are resampled within each task: task 0 always scores 0, task 1 always 1, so every resample's mean is ½
    # (resampling whole cells across tasks would spread it).
    matrix = [[0.0, 1.0], [0.0, 1.0], [0.0, 1.0]]
    assert stats.bootstrap_ci(matrix, "mean", reps=2000) == pytest.approx((0.5, 0.5))
    assert stats.bootstrap_ci(matrix, "iqm", reps=2000) == pytest.approx((0.5, 0.5))
    x = np.random.default_rng(2).random(5)
    lo, hi = stats.bootstrap_ci(x, "iqm", reps=5000, seed=3)
    assert lo <= stats.iqm(x) <= hi and (lo, hi) == stats.bootstrap_ci(x, "iqm", reps=5000, seed=3)
    assert lo >= x.min() and hi <= x.max()
    assert stats.probability_of_improvement_ci([1.0, 1.0], [0.0, 0.0], reps=300) == (1.0, 1.0)
    lo, hi = stats.probability_of_improvement_ci([0.2, 0.6, 0.9], [0.5, 0.5], reps=1000)
    assert 0.0 <= lo <= stats.probability_of_improvement([0.2, 0.6, 0.9], [0.5, 0.5]) <= hi <= 1.0
    s = stats.summary([0.2, 0.6], reference=[0.5], reps=500, poi_reps=300)
    assert s["iqm"] == pytest.approx(0.4) and s["p_improvement"] == pytest.approx(0.5)
    assert stats.summary([0.2, 0.6], reps=500)["p_improvement"] is None
    with pytest.raises(ValueError, match="unknown statistic"):
        stats.bootstrap_ci([1.0], "median")
    with pytest.raises(ValueError, match="finite"):
        stats.iqm([1.0, float("nan")])
    with pytest.raises(ValueError, match="non-empty"):
        stats.iqm([])


def test_learning_curve_of_a_seed_and_over_seeds():
    from scoop_gym.agents.leaderboard.curves import aggregate, seed_curve

    episodes = [{"steps": 10, "ok": False}, {"steps": 20, "ok": True}, {"steps": 30, "ok": True},
                {"steps": 40, "ok": True}]
    c = seed_curve(episodes, "ok", budget=40, points=4, window=2)
    assert c == {"steps": [10, 20, 30, 40], "success": [0.0, 0.5, 1.0, 1.0]}
    c0 = seed_curve(episodes, "ok", budget=40, points=2, window=10)
    assert c0 == {"steps": [20, 40], "success": [0.5, 0.75]}
    assert seed_curve(episodes[2:], "ok", 40, 4, 2)["success"][:2] == [None, None]  # no episode finished yet
    agg = aggregate([c, {"steps": c["steps"], "success": [None, 0.0, 0.0, 0.5]}])
    assert agg["seeds"] == [1, 2, 2, 2] and agg["iqm"] == [0.0, 0.25, 0.5, 0.75]
    assert agg["q25"][3] == pytest.approx(0.625) and agg["q75"][3] == pytest.approx(0.875)


# -- the manifest --------------------------------------------------------------------------------------------


@needs_rl
def test_full_plan_follows_the_protocol():
    from scoop_gym.agents.leaderboard.manifest import make_plan

    plan = make_plan(quick=False)
    assert plan.engines == ["mujoco", "pybullet"] and plan.tracks == ["control", "select", "design"]
    assert set(plan.hands) == {"ssg", "softhand"}
    learned = [u for u in plan.units if u.kind == "learned"]
    for track in plan.tracks:
        for hand in plan.hands:
            rows = {u.row for u in learned if u.track == track and u.hand == hand}
            assert rows, (track, hand)
            for row in rows:
                assert len([u for u in learned if (u.track, u.hand, u.row) == (track, hand, row)]) >= 5
    episodes = {u.spec["eval"].get("episodes") for u in plan.units if u.track != "design" and u.kind != "artifact"}
    assert episodes == {100}
    scratch = next(u for u in learned if u.row == "ppo-scratch")
    assert scratch.spec["row"]["steps"] >= 1_000_000 and "env_wrapper" not in scratch.spec["row"]["hyperparams"]
    assert {u.engine for u in plan.units} == {"mujoco"}  # the PyBullet column comes from transfer units
    assert plan.manifest["hands"]["softhand"]["catalog"] == ["2A", "2B", "2C", "2D", "none"]
    assert len({u.key for u in plan.units}) == len(plan.units)
    # A row whose algorithm agents/rl cannot train is listed with the reason, not run.
    assert plan.skipped == []  # every row of the manifest can run (DQN since agents/rl offers it)


@needs_rl
def test_bad_names_give_clear_errors(tmp_path, capsys):
    from scoop_gym.agents.leaderboard.manifest import make_plan

    from scoop_gym.cli import main

    with pytest.raises(ValueError, match="unknown track 'grasp'; valid: control, select, design"):
        make_plan(tracks="control,grasp")
    with pytest.raises(ValueError, match="unknown hand 'robotiq'; valid: ssg, softhand"):
        make_plan(hands="robotiq")
    with pytest.raises(ValueError, match="unknown engine 'bullet'"):
        make_plan(engines="bullet")
    assert main(["leaderboard", "--quick", "--track", "nope", "--out", str(tmp_path / "lb")]) == 2
    assert "unknown track 'nope'" in capsys.readouterr().err
    assert main(["leaderboard", "--quick", "--workers", "0", "--out", str(tmp_path / "lb")]) == 2
    bad = tmp_path / "bad.yml"
    bad.write_text("protocol: {}\nhands: {}\ntracks: {control: {rows: [{id: x, kind: magic}], reference: x}}\n")
    with pytest.raises(ValueError, match="kind must be reference or learned"):
        make_plan(manifest=bad)
    bad.write_text("protocol: {}\nhands: {}\ntracks: {design: {rows: [{id: x, kind: reference, policy: original}], "
                   "reference: x, method_baseline: ga}}\n")
    with pytest.raises(ValueError, match="method_baseline 'ga' is not one of its rows"):
        make_plan(manifest=bad)


# -- a quick run end to end ------------------------------------------------------------------------------------

ROW_FIELDS = ("track", "env_id", "policy", "kind", "hand", "engine", "physics_version", "dependencies", "lock_id",
              "seeds", "scores", "iqm", "iqm_ci95", "mean", "mean_ci95", "p_improvement", "p_improvement_ci95",
              "env_steps", "wall_seconds", "splits")
ARGS = ["--quick", "--hand", "ssg", "--engine", "mujoco,pybullet"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("mujoco")
    from scoop_gym.cli import main

    out = tmp_path_factory.mktemp("leaderboard")
    assert main(["leaderboard", *ARGS, "--out", str(out)]) == 0
    return out


def _records(out):
    return read_jsonl(out / "runs.jsonl", "key")


def test_quick_run_results_rows(quick_run):
    from scoop_gym.agents.leaderboard.render import render

    from scoop_gym import provenance
    from scoop_gym.sim.settings import PHYSICS_VERSION

    results = json.loads((quick_run / "results.json").read_text())
    rows = results["rows"]
    assert {r["track"] for r in rows} == {"control", "select", "design"}
    deps = provenance.dependency_set_id()
    for r in rows:
        for key in ROW_FIELDS:
            assert key in r, (r["policy"], key)
        assert r["physics_version"] == PHYSICS_VERSION and r["dependencies"] == deps
        assert r["lock_id"] == provenance.describe()["lock"]
        assert (r["mujoco_model_version"] is not None) == (r["engine"] == "mujoco")
        for split, s in r["splits"].items():
            assert len(s["scores"]) == len(r["seeds"]), (r["policy"], split)
            assert all(0.0 <= v <= 1.0 for v in s["scores"])
            lo, hi = s["iqm_ci95"]
            assert lo <= s["iqm"] <= hi
            lo, hi = s["mean_ci95"]
            assert lo <= s["mean"] <= hi
            lo, hi = s["p_improvement_ci95"]
            assert lo <= s["p_improvement"] <= hi
        assert r["scores"] == r["splits"][r["split"]]["scores"]
        learned = r["kind"] == "learned"
        stochastic = ("random", "ga", "cmaes", "random-search", "rollout-search", "ga-rerank", "ga-fc")
        assert len(r["seeds"]) == (2 if learned or r["policy"] in stochastic else 1)
        assert (r["env_steps"] > 0) == learned
    control = {r["policy"]: r for r in rows if r["track"] == "control" and r["engine"] == "mujoco"}
    assert set(control["ppo-residual"]["splits"]) == {"training", "heldout"}  # the generalization column
    design = {r["policy"]: r for r in rows if r["track"] == "design" and r["engine"] == "mujoco"}
    assert all("cost" in r for r in design.values())
    # The methods that run trials while designing say how many; the quasi-static ones run none.
    assert design["rollout-search"]["cost"]["trials_per_pair"] == 2  # quick: 2 designs x 1 trial
    assert 1 <= design["ga-rerank"]["cost"]["trials_per_pair"] <= 2  # up to 2 candidates x 1 trial
    assert design["ga"]["cost"]["trials_per_pair"] == 0 and design["ga-rerank"]["cost"]["evaluations_per_pair"] > 0
    assert design["ga-fc"]["cost"]["evaluations_per_pair"] > 0  # the GA on Ferrari-Canny's index, beside GII's
    # The PyBullet column: the references and each track's best learned row, nothing else.
    for track in ("control", "select", "design"):
        mine = [r for r in rows if r["track"] == track]
        best = [r["policy"] for r in mine if r["best_learned"] and r["engine"] == "mujoco"]
        transferred = {r["policy"] for r in mine if r["engine"] == "pybullet"}
        assert len(best) == 1
        assert transferred == {r["policy"] for r in mine if r["kind"] == "reference"} | set(best)
        assert all(r["trained_on"] == "mujoco" for r in mine if r["engine"] == "pybullet")
    assert results["skipped"] == []
    # Each track's headroom: its best reference against its best learned row, and which learned rows beat the
    # track's reference (the whole interval of their probability of improvement above one half).
    assert [(h["track"], h["hand"]) for h in results["headroom"]] == [(t, "ssg") for t in ("control", "select",
                                                                                          "design")]
    for h in results["headroom"]:
        mine = {r["policy"]: r for r in rows if r["track"] == h["track"] and r["engine"] == "mujoco"}
        assert mine[h["best_learned"]["policy"]]["best_learned"]
        assert h["best_reference"]["iqm"] == max(r["iqm"] for r in mine.values() if r["kind"] == "reference")
        assert h["gap"] == h["best_reference"]["iqm"] - h["best_learned"]["iqm"]
        assert h["learned_beating_reference"] == [p for p, r in mine.items() if r["kind"] == "learned"
                                                  and r["p_improvement_ci95"][0] > 0.5]
    # The design rule of issue 24: a method that runs trials replaces the GA if it beats it within 5x its cost.
    # Its baseline is the GA (the manifest's method_baseline), not the track's reference (the original scoop).
    [verdict] = results["design_verdict"]
    assert verdict["reference"] == "ga" and design["ga"]["reference"] == "original"
    assert {c["policy"] for c in verdict["candidates"]} == {"rollout-search", "ga-rerank", "ppo-rollout"}
    ga_cost = design["ga"]["cost"]["seconds_per_pair"]
    for c in verdict["candidates"]:
        assert c["cost_ratio"] == pytest.approx(design[c["policy"]]["cost"]["seconds_per_pair"] / ga_cost)
        assert c["p_improvement"] == stats.probability_of_improvement(design[c["policy"]]["scores"],
                                                                      design["ga"]["scores"])
        assert c["p_improvement_ci95"][0] <= c["p_improvement"] <= c["p_improvement_ci95"][1]
        assert c["qualifies"] == (c["p_improvement_ci95"][0] > 0.5 and c["cost_ratio"] <= 5.0)
    # Only a method scoop-gym design runs can become its default; the amortized designer is a trained policy.
    assert [c["policy"] for c in verdict["candidates"] if not c["design_method"]] == ["ppo-rollout"]
    qualifying = [c for c in verdict["candidates"] if c["qualifies"] and c["design_method"]]
    assert verdict["default"] == (max(qualifying, key=lambda c: c["iqm"])["policy"] if qualifying else None)
    # The run's cost: every unit's wall time, transfer units included.
    records = _records(quick_run)
    assert results["cost"]["units"] == len(records)
    assert results["cost"]["worker_seconds"] == pytest.approx(sum(r["wall_seconds"] for r in records))
    # The page is the rendering of the results file, and the curves it shows exist.
    assert (quick_run / "leaderboard.md").read_text() == render(results)
    page = render(results)
    assert page.count("**Headroom**") == 3 and "of worker time" in page and "**Design with rollouts**" in page
    # Embedded in a docs page (scripts/render_docs.py's leaderboard block): no title, figures from the page's folder.
    embedded = render(results, image_prefix="leaderboard/", title=False)
    assert not embedded.startswith("# ")
    assert embedded.count("](leaderboard/curves/") == len({c["png"] for c in results["curves"]})
    for c in results["curves"]:
        assert (quick_run / c["png"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert len(c["iqm"]) == len(c["steps"]) == len(c["q25"])
    assert {c["track"] for c in results["curves"]} == {"control", "select", "design"}


def test_quick_run_uses_the_same_episodes_for_every_policy(quick_run):
    records = [r for r in _records(quick_run) if r["kind"] != "artifact" and r["engine"] == "mujoco"]
    for track, split in (("control", "training"), ("control", "heldout"), ("select", "novel"),
                         ("design", "heldout")):
        objects = {json.dumps(r["splits"][split]["objects"]) for r in records if r["track"] == track}
        assert len(objects) == 1, (track, split)
    # The live oracle tries every scoop on the episode's scene: no policy succeeds where it fails.
    select = [r for r in records if r["track"] == "select"]
    oracle = np.array(next(r for r in select if r["row"] == "oracle")["splits"]["novel"]["values"])
    for r in select:
        assert np.all(np.array(r["splits"]["novel"]["values"]) <= oracle), r["row"]


def test_quick_run_resumes_without_running_again(quick_run, monkeypatch):
    from scoop_gym.agents.leaderboard import units

    from scoop_gym.cli import main

    before = (quick_run / "runs.jsonl").read_text()
    rows = json.loads((quick_run / "results.json").read_text())["rows"]

    def no_training(**kwargs):
        raise AssertionError("a finished unit was trained again")

    monkeypatch.setattr(units, "train_agent", no_training)
    assert main(["leaderboard", *ARGS, "--out", str(quick_run)]) == 0
    assert (quick_run / "runs.jsonl").read_text() == before
    assert json.loads((quick_run / "results.json").read_text())["rows"] == rows

    # A kill: the record of one learned run is missing and the log ends in a torn line. The re-run trains
    # that one run (only), and the log reads as before plus its new record.
    lines = before.splitlines()
    gone = next(i for i, line in enumerate(lines)
                if (lambda r: (r["row"], r["seed"], r["engine"]) == ("sac-scratch", 1, "mujoco"))(json.loads(line)))
    (quick_run / "runs.jsonl").write_text("\n".join(lines[:gone] + lines[gone + 1:]) + '\n{"key": "torn')
    trained = []
    monkeypatch.setattr(units, "train_agent", lambda **kw: trained.append(kw) or _real_train(**kw))
    assert main(["leaderboard", *ARGS, "--out", str(quick_run)]) == 0
    assert len(trained) == 1 and trained[0]["seed"] == 1 and trained[0]["algo"] == "sac"
    assert len(_records(quick_run)) == len(lines)


def _real_train(**kwargs):
    from scoop_gym.agents.rl.train import train

    return train(**kwargs)


def test_a_second_writer_is_refused(quick_run):
    from scoop_gym.agents.leaderboard.run import run_leaderboard

    from scoop_gym.runlock import RunLockedError, exclusive_run

    with exclusive_run(quick_run), pytest.raises(RunLockedError):
        run_leaderboard(quick_run, quick=True, tracks="control", hands="ssg", progress=False)


def test_status_counts_the_finished_units_and_estimates_the_rest(quick_run, tmp_path, capsys):
    from scoop_gym.agents.leaderboard.status import run_status

    from scoop_gym.cli import main

    records = _records(quick_run)
    rows = run_status(quick_run, quick=True, hands="ssg", engines="mujoco,pybullet")
    assert sum(r.done for r in rows) == sum(r.total for r in rows) == len(records)
    assert all(r.seconds_left == 0.0 for r in rows)
    assert sum(r.seconds_done for r in rows) == pytest.approx(sum(r["wall_seconds"] for r in records))
    # A run a third of the way: the same plan, fewer records; the rest is estimated where something finished.
    lines = (quick_run / "runs.jsonl").read_text().splitlines()
    (tmp_path / "runs.jsonl").write_text("\n".join(lines[:len(lines) // 3]) + "\n")
    part = run_status(tmp_path, quick=True, hands="ssg", engines="mujoco,pybullet")
    assert 0 < sum(r.done for r in part) == len(lines) // 3 < sum(r.total for r in part)
    # No transfer column before its track's first-engine units are all done.
    unsettled = {(r.track, r.hand) for r in part if r.engine == "mujoco" and r.done < r.total}
    assert unsettled and not [r for r in part if r.engine != "mujoco" and (r.track, r.hand) in unsettled]
    for r in part:
        if r.done == r.total:
            assert r.seconds_left == 0.0
        elif r.estimated_from == "this row":
            assert r.seconds_left > 0.0 and r.done > 0
    assert main(["leaderboard", "--status", *ARGS, "--out", str(tmp_path)]) == 0
    assert f"{len(lines) // 3} of " in capsys.readouterr().out


def test_status_estimates_a_transfer_row_from_its_tracks_other_transfers(quick_run, tmp_path):
    from scoop_gym.agents.leaderboard.status import run_status

    records = _records(quick_run)
    transfers = [r for r in records if r["kind"] == "transfer" and r["track"] == "control"]
    dropped = transfers[0]
    gone = [r for r in transfers if r["row"] == dropped["row"]]
    kept = [r["wall_seconds"] for r in transfers if r["row"] != dropped["row"]]
    assert gone and kept
    # Written from the records, not the raw log: another test appends a torn line to it.
    lines = [json.dumps(r) for r in records if r["key"] not in {g["key"] for g in gone}]
    (tmp_path / "runs.jsonl").write_text("\n".join(lines) + "\n")
    rows = run_status(tmp_path, quick=True, hands="ssg", engines="mujoco,pybullet")
    row, = [r for r in rows if (r.track, r.row, r.engine) == ("control", dropped["row"], "pybullet")]
    assert (row.done, row.total, row.estimated_from) == (0, len(gone), "the track's transfers")
    assert row.seconds_left == pytest.approx(len(gone) * statistics.median(kept))


def test_a_partial_board_holds_the_finished_rows_and_lists_the_rest(quick_run, tmp_path, capsys):
    from scoop_gym.agents.leaderboard.partial import partial_results

    from scoop_gym.cli import main

    full = json.loads((quick_run / "results.json").read_text())
    # Half the records: the rows whose every seed is among them are on the board, with the full run's figures.
    lines = (quick_run / "runs.jsonl").read_text().splitlines()
    run = tmp_path / "run"
    run.mkdir()
    (run / "runs.jsonl").write_text("\n".join(lines[:len(lines) // 2]) + "\n")
    part = partial_results(run, quick=True, hands="ssg", engines="mujoco,pybullet")
    have = {r["key"] for r in _records(run)}
    by_full = {(r["track"], r["policy"], r["hand"], r["engine"]): r for r in full["rows"]}
    assert part["rows"] and len(part["rows"]) < len(full["rows"])
    for row in part["rows"]:
        assert set(row["units"]) <= have
        twin = by_full[(row["track"], row["policy"], row["hand"], row["engine"])]
        assert row["scores"] == twin["scores"] and row["seeds"] == twin["seeds"]
    info = part["partial"]
    assert info["units_done"] == len(lines) // 2 - sum(json.loads(x)["kind"] == "transfer"
                                                          for x in lines[:len(lines) // 2])
    on_board = {(r["track"], r["policy"], r["hand"], r["engine"]) for r in part["rows"]}
    assert on_board.isdisjoint({(m["track"], m["policy"], m["hand"], m["engine"]) for m in info["still_to_run"]})
    assert all(m["done"] < m["planned"] for m in info["still_to_run"]) and info["still_to_run"]
    # The command writes the board elsewhere, marked partial; never into the run's own folder.
    dest = tmp_path / "partial"
    assert main(["leaderboard", *ARGS, "--out", str(run), "--partial", str(dest)]) == 0
    page = (dest / "leaderboard.md").read_text()
    assert "**A partial board**" in page and "## Still to run" in page
    assert json.loads((dest / "results.json").read_text())["partial"]["units_planned"] == info["units_planned"]
    assert "rows still to run" in capsys.readouterr().out
    assert main(["leaderboard", *ARGS, "--out", str(run), "--partial", str(run)]) == 2
    assert main(["leaderboard", *ARGS, "--out", str(tmp_path / "empty"), "--partial", str(dest)]) == 2


def test_pauses_from_outside_leave_the_units_wall_times(tmp_path):
    from scoop_gym.agents.leaderboard.pauses import active_seconds, read_pauses, without_pauses

    record = {"wall_seconds": 100.0, "finished": "2026-12-24T05:01:40+00:00"}  # ran 05:00:00-05:01:40
    (tmp_path / "pauses.jsonl").write_text(
        '{"start": "2026-12-24T04:59:00+00:00", "end": "2026-12-24T05:00:10+00:00", "why": "bench"}\n'
        '{"start": "2026-12-24T05:01:00+00:00", "end": "2026-12-24T05:01:20+00:00"}\n'
        '{"start": "2026-12-24T06:00:00+00:00", "end": "2026-12-24T06:10:00+00:00"}\n')
    pauses = read_pauses(tmp_path)
    assert active_seconds(record, pauses) == pytest.approx(100.0 - 10.0 - 20.0)  # the overlaps only
    assert without_pauses({"k": record}, pauses)["k"]["paused_seconds"] == pytest.approx(30.0)
    assert record["wall_seconds"] == 100.0  # the record itself is left as it is
    assert read_pauses(tmp_path / "nowhere") == []
    (tmp_path / "pauses.jsonl").write_text('{"start": "2026-12-24T05:00:00+00:00"}\n')
    with pytest.raises(ValueError, match="pauses.jsonl:1"):
        read_pauses(tmp_path)
