"""The benchmark harness measures what it says (figures themselves go in the docs, never in asserts)."""

from __future__ import annotations

import time

import pytest

from scoop_gym import bench
from scoop_gym.sim.settings import SolverSettings


def test_grasp_overhead_compares_the_same_physics_and_sees_what_the_env_adds(monkeypatch):
    # The raw replay must end where the env's trial ended (bench_grasp_overhead raises otherwise): reading the
    # state each control step does not change the physics, so the ratio compares like with like.
    # What env.step does beyond the physics is what the ratio measures: make it cost DELAY more per control step
    # (in the success test, which the raw replay skips) and the overhead must grow by about that much.
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    delay = 0.004  # s per control step; ~140 steps: ~0.6 s against a raw replay of ~0.3 s
    evaluate = ScoopGraspEnv._evaluate

    def slower_evaluate(self):
        time.sleep(delay)
        return evaluate(self)

    monkeypatch.setattr(ScoopGraspEnv, "_evaluate", slower_evaluate)
    r = bench.bench_grasp_overhead("ssg", "OS", repeats=1)
    assert (r["hand"], r["scoop"]) == ("ssg", "OS")  # the row names the hand (its report formats it)
    assert r["control_steps"] > 50 and r["physics_steps"] == r["control_steps"] * SolverSettings().substeps
    added = r["control_steps"] * delay
    # The env run sleeps `added` in all (time.sleep sleeps at least that long), the replay not at all; half of it
    # leaves room for timing noise between the two physics runs. A ratio upside down, or timing one run twice,
    # stays near or under 1.
    assert r["overhead_ratio"] > 1.0 + 0.5 * added / r["raw_seconds"]
    assert r["env_seconds"] - r["raw_seconds"] > 0.5 * added
    assert r["overhead_percent"] > 50.0 * added / r["raw_seconds"]


def test_report_lists_both_overhead_measures():
    row = {"hand": "ssg", "scoop": "OS", "env_us_per_physics_step": 200.0, "raw_us_per_physics_step": 160.0,
           "overhead_ratio": 1.25, "overhead_percent": 25.0}
    trial = {"hand": "ssg", "scoop": "OS", "trials_per_s_per_core": 3.0, "ms_per_trial": 333.0,
             "control_steps_per_trial": 140.0, "successes": 2, "trials": 2}
    result = {"machine": {"cpu": "cpu", "cores": 2, "python": "3", "pybullet": "3", "load_average": [0.1]},
              "quick": True, "trials": [trial], "env_overhead": [row],
              "grasp_overhead": [dict(row, overhead_percent=9.0)], "pool": None}
    text = bench.format_report(result)
    assert "hand holding still" in text and "one scripted grasp" in text
    assert "+25.0%" in text and "+9.0%" in text


def test_report_names_the_physics_of_the_run():
    trial = {"hand": "ssg", "scoop": "OS", "trials_per_s_per_core": 3.0, "ms_per_trial": 333.0,
             "control_steps_per_trial": 140.0, "successes": 2, "trials": 2}
    base = {"machine": {"cpu": "cpu", "cores": 1, "python": "3", "pybullet": "3"}, "quick": True,
            "trials": [trial], "env_overhead": [], "grasp_overhead": [], "pool": None}
    now = bench.format_report({**base, "physics": vars(SolverSettings())})
    assert "physics: 360 Hz, 50 iterations, friction pyramid, 9 physics steps per control step" in now
    # A result file written before physics version 2 has no friction field: it ran with the cone.
    old = {"time_step": 1 / 240, "solver_iterations": 50, "substeps": 6}
    assert "240 Hz, 50 iterations, friction cone, 6 physics" in bench.format_report({**base, "physics": old})
    both = bench.format_report({**base, "physics": vars(SolverSettings()), "engines": ["pybullet", "mujoco"]})
    assert ("physics: pybullet 360 Hz, 50 iterations, friction pyramid; mujoco 360 Hz, Newton solver, elliptic "
            "friction cone, 9 physics steps") in both


def test_report_names_the_dependency_set_and_whether_it_is_the_lock():
    trial = {"hand": "ssg", "scoop": "OS", "trials_per_s_per_core": 3.0, "ms_per_trial": 333.0,
             "control_steps_per_trial": 140.0, "successes": 2, "trials": 2}
    base = {"machine": {"cpu": "cpu", "cores": 1, "python": "3", "pybullet": "3"}, "quick": True,
            "trials": [trial], "env_overhead": [], "grasp_overhead": [], "pool": None}
    locked = {"physics_version": 2, "dependencies": "aaaaaaaaaaaa", "lock": "aaaaaaaaaaaa"}
    assert "dependencies: aaaaaaaaaaaa, the lock's" in bench.format_report({**base, "provenance": locked})
    other = dict(locked, dependencies="bbbbbbbbbbbb")
    assert "not the lock (aaaaaaaaaaaa)" in bench.format_report({**base, "provenance": other})
    assert "dependencies" not in bench.format_report(base)  # a result file from before the lock


def test_design_ga_bench_optimizes_the_quality_asked_and_reports_it(monkeypatch):
    # The GA's cost per pair depends on the index (force_margin solves an LP per design): the figure must be of
    # the index asked, and say which.
    import scoop_gym.agents.design.bench as design_bench

    seen = []

    def design_pair(settings, pair):
        seen.append(settings.quality)
        return {"seconds": 1.0, "generations": 5, "evaluations": 500}

    monkeypatch.setattr(design_bench, "design_pair", design_pair)
    row = design_bench.bench_ga("ssg", 2, quality="force_margin")
    assert seen == ["force_margin"] * 2 and row["quality"] == "force_margin"
    assert design_bench.bench_ga("ssg", 1)["quality"] == "gii"
    text = design_bench.format_report({"quality": "force_margin", "evaluator": [], "ga": [row], "pool": []})
    assert "(e) GA per object-wall pair (force_margin)" in text
    assert "(gii)" in design_bench.format_report({"evaluator": [], "ga": [row], "pool": []})  # an old result file


def test_design_pool_bench_runs_the_method_asked_and_the_hands_default(monkeypatch):
    import scoop_gym.agents.design.bench as design_bench
    from scoop_gym.agents.design.methods import METHODS, default_method

    seen = []

    def run_design(settings, objects, out, workers, limit):
        seen.append((settings.optimizer, settings.objective, workers, limit))
        return [{"seconds": 1.5}] * limit

    monkeypatch.setattr(design_bench, "run_design", run_design)
    row = design_bench.bench_design_pool("ssg", 3, workers=2, method="rollout-search")
    assert seen == [("random", "rollout", 1, 3), ("random", "rollout", 2, 3)]
    assert row["method"] == "rollout-search" and row["seconds_per_pair_median"] == 1.5
    assert row["projected_300_pairs_minutes"] == pytest.approx(100 * row["pool_seconds"] / 60)
    seen.clear()
    assert design_bench.bench_design_pool("softhand", 1)["method"] == default_method("softhand")
    assert seen[0][:2] == (METHODS[default_method("softhand")]["optimizer"],
                           METHODS[default_method("softhand")]["objective"])
    assert "pairs, rollout-search: 1 worker" in design_bench.format_report({"evaluator": [], "ga": [], "pool": [row]})


def test_timed_physics_times_the_raw_steps_of_worlds_built_inside_it():
    # The clock must hold the physics steps' time alone: stepping takes longer than its steps, and a world built
    # outside the block is not timed (its step function was bound before).
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
    from scoop_gym.sim import timed_physics

    for engine in ("pybullet", "mujoco"):
        outside = ScoopGraspEnv(hand="ssg", scoop="OS", object="tea_box", engine=engine)
        outside.reset(seed=0)
        clock = [0.0]
        with timed_physics(engine, clock):
            inside = ScoopGraspEnv(hand="ssg", scoop="OS", object="tea_box", engine=engine)
            inside.reset(seed=0)
            clock[0] = 0.0  # the reset's settling steps count too; time a known stretch alone
            step = inside.world.physics_step
            t0 = time.perf_counter()
            for _ in range(200):
                step()
            elapsed = time.perf_counter() - t0
            before = clock[0]
            outside_step = outside.world.physics_step
            for _ in range(200):
                outside_step()
        assert 0.0 < before <= elapsed and clock[0] == before, engine
        inside.close()
        outside.close()
        again = [0.0]
        with timed_physics(engine, again):
            pass
        assert again == [0.0]


def test_training_trials_bench_reports_trials_over_their_physics():
    r = bench.bench_training_trials("ssg", "OS", per_object=1, repeats=1, engine="mujoco")
    assert r["trials"] == 10 and r["objects"] == "training"  # one trial on each training object
    assert r["physics_seconds"] > 0 and r["physics_ratio"] > 1.0  # a trial costs more than its raw physics
    assert abs(r["trials_per_s_per_core"] - r["trials"] / r["seconds"]) < 1e-9


def test_ppo_throughput_trains_the_leaderboard_rows_on_one_env():
    from scoop_gym.agents.rl import throughput

    r = throughput.bench_ppo("ssg", "mujoco", "scratch", steps=128, repeats=1)
    assert (r["hand"], r["engine"], r["variant"], r["steps"]) == ("ssg", "mujoco", "scratch", 128)
    assert r["env_steps_per_s_per_core"] > 0 and r["episodes"][0] >= 1
    text = throughput.format_report({"ppo": [r], "target": {"target": 1000.0, "env_steps_per_s_per_core": 10.0,
                                                            "met": False}})
    assert "ssg      scratch" in text and "NOT met" in text
    import pytest

    with pytest.raises(ValueError, match="unknown PPO variant"):
        throughput.bench_ppo("ssg", "mujoco", "distilled")
