"""The design run: pairs, rows, resuming after a kill, and the ScoopDesign-v0 objective."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from scoop_gym.agents.design.runner import DesignSettings, make_pairs, read_designs, run_design

from scoop_gym.objects import resolve_objects

OBJECTS = "tea_box,drink_can,foam_ball,wooden_ball,pringles_standing,plush_toy,coffee_mug,large_box"
ROW_FIELDS = {"pair", "object", "wall_angle", "dx", "dy", "length", "width", "gamma_s", "gamma_h", "objective",
              "gii", "alignment", "generations", "evaluations", "seconds", "seed", "feasible", "hand"}


def _strip(rows):
    """Rows without their wall-clock field, for exact comparison."""
    return [{k: v for k, v in r.items() if k != "seconds"} for r in rows]


def test_pairs_are_seeded_and_named_per_object():
    objects = resolve_objects("tea_box,drink_can")
    pairs = make_pairs(objects, orientations=3, seed=4)
    assert [p.name for p in pairs] == [f"{o}#{k}" for o in ("tea_box", "drink_can") for k in range(3)]
    assert all(0.0 <= p.wall_angle < 2 * math.pi for p in pairs)
    # An object's wall angles depend on the seed and its name, not on the other objects.
    alone = make_pairs(resolve_objects("drink_can"), orientations=3, seed=4)
    assert [p.wall_angle for p in alone] == [p.wall_angle for p in pairs[3:]]
    assert [p.wall_angle for p in make_pairs(objects, 3, seed=5)] != [p.wall_angle for p in pairs]
    with pytest.raises(ValueError, match="orientations"):
        make_pairs(objects, orientations=0)


def test_run_rows_have_the_documented_fields_and_do_not_depend_on_workers(tmp_path):
    settings = DesignSettings(hand="ssg", population=16, seed=1, orientations=2)
    objects = resolve_objects("tea_box,drink_can")
    serial = run_design(settings, objects, tmp_path / "a", workers=1)
    pooled = run_design(settings, objects, tmp_path / "b", workers=2)
    assert len(serial) == 4 and ROW_FIELDS <= set(serial[0])
    assert _strip(serial) == _strip(pooled)
    for row in serial:
        assert row["hand"] == "ssg" and row["evaluations"] >= 16
        if row["feasible"]:
            assert row["objective"] == pytest.approx(row["gii"] + 1 / (1 + row["alignment"]), abs=1e-9)
            assert 0.03 <= row["length"] <= 0.14  # SI: metres
    json.loads((tmp_path / "a" / "run.json").read_text())  # settings recorded


def test_resume_refuses_other_settings(tmp_path):
    objects = resolve_objects("tea_box")
    run_design(DesignSettings(hand="ssg", population=8, orientations=1), objects, tmp_path, workers=1)
    with pytest.raises(ValueError, match="other settings"):
        run_design(DesignSettings(hand="ssg", population=10, orientations=1), objects, tmp_path, workers=1)


def test_a_rollout_run_pins_its_engine_and_seeds_each_pair_apart(tmp_path):
    from scoop_gym.agents.design.objectives import RolloutObjective
    from scoop_gym.agents.design.rerank import trial_seed
    from scoop_gym.agents.design.runner import design_pair

    objects = resolve_objects("tea_box")
    rollout = DesignSettings(hand="ssg", optimizer="random", objective="rollout", budget=2, population=2,
                             rollout_trials=1, orientations=2, rollout_engine="mujoco")
    rows = run_design(rollout, objects, tmp_path / "rollout", workers=1)
    stored = json.loads((tmp_path / "rollout" / "run.json").read_text())
    assert stored["rollout_engine"] == "mujoco" and stored["rollout_seed_scheme"] == 2
    with pytest.raises(ValueError, match="rollout_engine"):
        run_design(DesignSettings(**{**rollout.__dict__, "rollout_engine": "pybullet"}), objects,
                   tmp_path / "rollout", workers=1)
    # A rollout run folder from before the engine was stored ran PyBullet with the run's seed for every pair: a
    # resume on MuJoCo is refused rather than mixing engines and seed schemes.
    del stored["rollout_engine"], stored["rollout_seed_scheme"]
    (tmp_path / "rollout" / "run.json").write_text(json.dumps(stored))
    with pytest.raises(ValueError, match="other settings"):
        run_design(rollout, objects, tmp_path / "rollout", workers=1)
    # The objective's trials are each pair's own: pair 1's design is the one its seeded rates pick.
    pair = make_pairs(objects, 2)[1]
    objective = RolloutObjective("ssg", pair.obj, pair.wall_angle, 1, seed=trial_seed(0, 1), engine="mujoco")
    x = np.array([rows[1][k] for k in ("dx", "dy", "length", "width", "gamma_s", "gamma_h")])
    assert rows[1]["objective"] == objective.success_rate(x)
    assert design_pair(rollout, pair)["objective"] == rows[1]["objective"]
    # A quasi-static run does not depend on the rollout engine: it is not pinned, and a resume with another passes.
    gii = DesignSettings(hand="ssg", population=8, orientations=1)
    run_design(gii, objects, tmp_path / "gii", workers=1)
    assert "rollout_engine" not in json.loads((tmp_path / "gii" / "run.json").read_text())
    run_design(DesignSettings(hand="ssg", population=8, orientations=1, rollout_engine="pybullet"), objects,
               tmp_path / "gii", workers=1)


def test_killed_design_run_resumes_with_every_pair_exactly_once(tmp_path):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "scoop_gym.cli", "design", "--hand", "ssg", "--method", "ga",
           "--objects", OBJECTS, "--orientations", "2", "--population", "20", "--seed", "3", "--workers", "1",
           "--out", str(out)]
    log = out / "designs.jsonl"
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if log.exists() and log.read_text().count("\n") >= 2:
                break
            time.sleep(0.02)
        assert proc.poll() is None, "the run finished before it could be killed"
        os.killpg(proc.pid, signal.SIGKILL)
    finally:
        proc.wait()
    rows_at_kill = read_designs(log)
    n_pairs = 16
    assert 2 <= len(rows_at_kill) < n_pairs
    with open(log, "a") as fh:
        fh.write('{"pair": "torn')  # what a kill in the middle of a write leaves
    settings = DesignSettings(hand="ssg", population=20, seed=3, orientations=2)
    objects = resolve_objects(OBJECTS)
    resumed = run_design(settings, objects, out, workers=2)
    names = [json.loads(line)["pair"] for line in log.read_text().splitlines() if line.startswith('{"pair": "')
             and line.endswith("}")]
    assert sorted(names) == sorted({p.name for p in make_pairs(objects, 2, 3)})  # each pair exactly once
    assert len(resumed) == n_pairs
    fresh = run_design(settings, objects, tmp_path / "fresh", workers=1)
    assert _strip(resumed) == _strip(fresh)  # resuming changes no result


def test_random_search_can_match_the_ga_budget_per_pair(tmp_path):
    objects = resolve_objects("drink_can")
    ga = run_design(DesignSettings(hand="softhand", population=12, orientations=2), objects, tmp_path / "ga")
    matched = run_design(DesignSettings(hand="softhand", optimizer="random", population=12, orientations=2,
                                        budget_match=str(tmp_path / "ga")), objects, tmp_path / "random")
    assert [r["evaluations"] for r in matched] == [r["evaluations"] for r in ga]
    with pytest.raises(ValueError, match="budget_match"):
        DesignSettings(hand="ssg", budget_match=str(tmp_path / "ga")).check()


def test_bad_settings_are_refused():
    for bad in ({"optimizer": "anneal"}, {"objective": "vibes"}, {"population": 0}, {"tolerance": -1.0},
                {"rollout_engine": "bullet3"}):
        with pytest.raises(ValueError):
            DesignSettings(hand="ssg", **bad).check()


def test_scoop_design_env_rewards_the_quasi_static_objective():
    import gymnasium as gym

    from scoop_gym.design import CATALOGS
    from scoop_gym.design.space import to_unit_cube
    from scoop_gym.grasp.topgrasp import TopGraspEvaluator

    env = gym.make("ScoopDesign-v0", hand="ssg", objects="drink_can", wall_angle=0.5)
    try:
        obs, info = env.reset(seed=0)
        assert obs.shape == (9,) and info["wall_angle"] == 0.5
        os_ = CATALOGS["ssg"]["OS"]
        x = np.r_[os_.to_vector(), 0.5 + os_.gamma_s]
        action = to_unit_cube(x) * 2 - 1
        _, reward, terminated, truncated, info = env.step(action.astype(np.float32))
        expected = TopGraspEvaluator("ssg", resolve_objects("drink_can")[0], 0.5).evaluate(x)
        assert terminated and truncated  # the one step is the episode; truncated by gym.make's 1-step TimeLimit
        assert reward == pytest.approx(expected.objective, abs=1e-5)  # float32 action round-off
        assert info["feasible"] and reward > 1.0
        env.reset(seed=0)
        with pytest.raises(ValueError, match="finite"):
            env.step(np.full(6, np.nan, dtype=np.float32))
    finally:
        env.close()


def test_fidelity_study_scores_designs_both_ways_and_resumes(tmp_path):
    from scoop_gym.agents.design.fidelity import load_summary, run_fidelity

    run = tmp_path / "run"
    run_design(DesignSettings(hand="ssg", population=12, orientations=2), resolve_objects("drink_can,tea_box"),
               run)
    summary = run_fidelity(run, pairs=2, random_designs=1, trials=1, objects="training")
    # Per pair: the design, the 4 SSG catalog scoops, one random design.
    assert summary["combinations"] == 12 and summary["pairs"] == 2
    assert summary["n_feasible"] + summary["n_infeasible"] == 12
    assert set(summary["by_source"]) == {"designed", "OS", "1A", "1B", "1C", "random"}
    rho = summary["spearman_objective_success"]
    assert rho is None or -1.0 <= rho <= 1.0
    out = run / "fidelity"
    assert (out / "fidelity.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "Spearman" in (out / "fidelity.md").read_text()
    trials_logged = (out / "trials.jsonl").read_text().count("\n")
    assert trials_logged == 12
    again = run_fidelity(run, pairs=2, random_designs=1, trials=1, objects="training")
    assert (out / "trials.jsonl").read_text().count("\n") == trials_logged  # resumed: no trial re-run
    assert again == load_summary(out / "fidelity.json")


def test_ray_backend_gives_the_process_pool_rows(tmp_path):
    pytest.importorskip("ray")
    settings = DesignSettings(hand="ssg", population=12, orientations=2)
    objects = resolve_objects("tea_box,drink_can")
    local = run_design(settings, objects, tmp_path / "pool", workers=2)
    ray_rows = run_design(settings, objects, tmp_path / "ray", workers=2, backend="ray")
    assert _strip(ray_rows) == _strip(local)
    with pytest.raises(ValueError, match="unknown backend"):
        run_design(settings, objects, tmp_path / "x", backend="dask")


def test_objects_whose_names_share_a_prefix_draw_apart():
    # Scheme 1 seeded from a name's first 8 bytes only: these pairs drew the same wall angles.
    from scoop_gym.agents.design.runner import make_pairs, name_entropy

    from scoop_gym.objects import ObjectSpec

    for a, b in (("pringles_standing", "pringles_lying"), ("large_marker", "large_marble")):
        assert name_entropy(a) != name_entropy(b)
        specs = [ObjectSpec(n, 0.1, "box", {"size": [0.05, 0.05, 0.05]}) for n in (a, b)]
        first, second = make_pairs(specs, orientations=3, seed=0)[:3], make_pairs(specs, orientations=3, seed=0)[3:]
        assert [p.wall_angle for p in first] != [p.wall_angle for p in second]
    # Stable across processes, machines and releases (no salted hash()): the value the published runs used.
    assert name_entropy("tea_box") == 116957586884755020948893532249425403570
