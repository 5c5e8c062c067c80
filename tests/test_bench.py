"""The benchmark harness measures what it says (figures themselves go in the docs, never in asserts)."""

from __future__ import annotations

import time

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
