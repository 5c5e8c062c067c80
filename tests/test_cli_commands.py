"""Every ``scoop-gym`` subcommand and flag: each has its help, parses what it parsed before the CLI became a
package, and runs (tiny budgets) or hands its arguments to the library unchanged where a run takes minutes.

``cli_flags.json`` was recorded from the single-module parser (before ``scoop_gym/cli/``): for each
subcommand, an argv that gives every flag a value, and the namespace it parsed to, and the defaults.
Commands run elsewhere: evaluate, export-stl, demo (test_cli.py), cluster (test_cluster.py), collect,
train-selector, select (test_collect.py), design over a subprocess (test_design_run.py), train, eval
(test_rl.py).
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from fake_datasets import write_dataset

from scoop_gym.cli import build_parser, main

RECORDED = json.loads((Path(__file__).with_name("cli_flags.json")).read_text())
COMMANDS = ("evaluate", "design", "cluster", "fidelity", "collect", "train-selector", "select", "evaluate-selector",
            "experiment", "pipeline", "demo", "export-stl", "bench", "validate", "train", "eval", "leaderboard")


def _parsed(argv: list[str], recorded: dict) -> dict:
    """What ``argv`` parses to, restricted to the recorded names (new flags may join; none may go)."""
    ns = vars(build_parser().parse_args(argv))
    assert callable(ns.pop("func"))
    assert recorded.keys() <= ns.keys(), sorted(recorded.keys() - ns.keys())
    return {k: ns[k] for k in recorded}


def test_every_command_of_before_is_still_there_in_order():
    assert tuple(RECORDED) == tuple(sorted(COMMANDS))
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert tuple(sub.choices) == COMMANDS


@pytest.mark.parametrize("command", COMMANDS)
def test_help_of_every_command(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([command, "--help"])
    assert exit_.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: scoop-gym {command}")
    for flag in RECORDED[command]["every_flag"]:
        if flag.startswith("--"):
            assert flag in out, flag


# Flags whose default became the design method's (``--method``): they parse to None, and the method ``ga`` (the
# source's, the one default before methods existed) gives the recorded defaults.
METHOD_DEFAULTS = {"design": ("optimizer", "objective", "budget", "population", "rollout_trials",
                              "stall_generations", "tolerance")}


@pytest.mark.parametrize("command", COMMANDS)
def test_every_flag_of_before_parses_to_the_same_values(command):
    from scoop_gym.agents.design.methods import method_settings

    recorded = RECORDED[command]
    assert _parsed(recorded["every_flag"], recorded["parses_to"]) == recorded["parses_to"]
    defaults = dict(recorded["defaults"])
    by_method = {k: defaults.pop(k) for k in METHOD_DEFAULTS.get(command, ())}
    assert _parsed(recorded["required_only"], defaults) == defaults
    if by_method:
        assert _parsed(recorded["required_only"], by_method) == dict.fromkeys(by_method)
        ga = method_settings("ssg", "ga")
        assert {k: getattr(ga, k) for k in by_method} == by_method


# -- commands not run elsewhere ------------------------------------------------------------------------------


@pytest.fixture
def selector_files(tmp_path):
    """An (untrained) SSG selector for 1C and OS, its training data and novel test scenes."""
    from scoop_gym.agents.selector.model import VoxNet
    from scoop_gym.agents.selector.train import save_checkpoint

    scoops = ["1C", "OS"]
    model = save_checkpoint(tmp_path / "selector.pt", VoxNet(2), {"scoop_names": scoops, "hand": "ssg"})
    train = write_dataset(tmp_path / "train", scoops, [("drink_can", [1, 0]), ("tea_box", [0, 1])], trials=5)
    novel = [(o, [3, 2]) for o in ("novel_sphere", "novel_cylinder", "novel_box") for _ in range(2)]
    test = write_dataset(tmp_path / "novel", scoops, novel, trials=5)
    return ["--model", str(model), "--train", str(train), "--test", str(test)], tmp_path


def test_evaluate_selector_writes_its_report(selector_files, capsys):
    args, tmp = selector_files
    assert main(["evaluate-selector", *args]) == 0
    out = tmp / "novel" / "selection"
    assert {p.name for p in out.iterdir()} >= {"selection.json", "selection.md", "selection.png"}
    assert json.loads((out / "selection.json").read_text())["versus_reference"]["reference"] == "OS"
    assert "oracle" in capsys.readouterr().out.lower()


@pytest.mark.parametrize("number", [1, 2])
def test_experiments_1_and_2_write_their_reports(selector_files, number):
    args, tmp = selector_files
    out = tmp / f"exp{number}"
    assert main(["experiment", str(number), *args, "--out", str(out)]) == 0
    assert (out / "report.md").read_text().startswith(f"# Exp {number}")
    assert json.loads((out / "result.json").read_text())["experiment"] == number


def test_experiment_3_hands_its_pose_search_to_the_library(selector_files, monkeypatch):
    # Exp 3 searches hand poses by trials (minutes): check what reaches it, then write a stand-in result.
    from scoop_gym.agents.experiments import experiments as ex

    args, tmp = selector_files
    seen = {}

    def exp3(model, train, test, folder, out, search, workers, progress, model_scoops):
        seen.update(out=out, search=search, workers=workers)
        return ex.exp2(model, train, test, folder, model_scoops=model_scoops)

    monkeypatch.setattr(ex, "exp3", exp3)
    assert main(["experiment", "3", *args, "--pose-candidates", "5", "--pose-trials", "2", "--seed", "7",
                 "--workers", "1"]) == 0
    assert seen["out"] == tmp / "novel" / "exp3" and seen["workers"] == 1
    assert (seen["search"].candidates, seen["search"].trials, seen["search"].seed) == (5, 2, 7)
    assert main(["experiment", "3", *args, "--pose-trials", "0"]) == 2


def test_pipeline_hands_its_settings_to_the_library(tmp_path, monkeypatch, capsys):
    # The real chain runs in test_pipeline.py (library budgets); --quick takes minutes.
    import scoop_gym.agents.pipeline as pipeline

    calls = []

    def run_pipeline(hand, out, quick, seed, workers, engine):
        calls.append((hand, Path(out), quick, seed, workers, engine))
        Path(out).mkdir(parents=True, exist_ok=True)
        (Path(out) / "report.md").write_text("# the report\n")

    monkeypatch.setattr(pipeline, "run_pipeline", run_pipeline)
    monkeypatch.chdir(tmp_path)
    assert main(["pipeline", "--hand", "SoftHand", "--quick", "--seed", "4", "--workers", "1"]) == 0
    assert calls == [("softhand", Path("runs/pipeline-softhand-quick"), True, 4, 1, "pybullet")]
    assert main(["pipeline", "--hand", "ssg", "--engine", "mujoco", "--workers", "1"]) == 0
    assert calls[-1] == ("ssg", Path("runs/pipeline-ssg-mujoco"), False, 0, 1, "mujoco")
    assert "# the report" in capsys.readouterr().out
    assert main(["pipeline", "--hand", "tripod"]) == 2


def test_design_then_fidelity_from_the_command_line(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["design", "--hand", "ssg", "--method", "ga", "--objects", "drink_can", "--orientations", "1",
                 "--population", "8", "--stall-generations", "1", "--workers", "1", "--out", str(run)]) == 0
    assert len((run / "designs.jsonl").read_text().splitlines()) == 1
    assert main(["fidelity", str(run), "--pairs", "1", "--random", "0", "--trials", "1", "--objects", "training",
                 "--workers", "1"]) == 0
    summary = json.loads((run / "fidelity" / "fidelity.json").read_text())["summary"]
    assert summary["pairs"] == 1 and summary["combinations"] == 5  # the design and the 4 SSG catalog scoops
    assert "Spearman" in capsys.readouterr().out


def test_design_with_rerank_from_the_command_line(tmp_path, capsys):
    run = tmp_path / "run"
    assert main(["design", "--hand", "ssg", "--method", "ga", "--objects", "drink_can", "--orientations", "1",
                 "--population", "8", "--stall-generations", "1", "--workers", "1", "--rerank", "2",
                 "--rerank-trials", "1", "--out", str(run)]) == 0
    [row] = [json.loads(line) for line in (run / "designs.jsonl").read_text().splitlines()]
    assert row["rerank_trials_run"] == 2 * 1 and len(row["rerank_rates"]) == 2
    assert json.loads((run / "run.json").read_text())["rerank"] == 2
    assert "re-ranked by trials on 1 pairs" in capsys.readouterr().out
    assert main(["design", "--hand", "ssg", "--objective", "rollout", "--rerank", "2", "--out", str(tmp_path / "x")]) \
        == 2  # a clear error: re-ranking is for the quasi-static objective's candidates


def test_bench_runs_at_the_physics_asked_and_writes_its_figures(tmp_path, monkeypatch):
    # The benchmarks take a minute or more (tests/test_bench.py checks their parts): check the plumbing.
    import scoop_gym.agents.design.bench as design_bench

    import scoop_gym.bench as bench
    from scoop_gym.sim.settings import SolverSettings

    seen = {}
    monkeypatch.setattr(bench, "run", lambda quick, solver, engines: seen.update(trials=(quick, solver, engines))
                        or {"trials": []})
    monkeypatch.setattr(design_bench, "run",
                        lambda quick, cores, quality: seen.update(design=(quick, quality)) or {"ga": []})
    out = tmp_path / "bench.json"
    assert main(["bench", "--quick", "--hz", "480", "--iterations", "20", "--out", str(out)]) == 0
    assert seen == {"trials": (True, SolverSettings.from_rate(480, 20), ("pybullet",)), "design": (True, "gii")}
    assert set(json.loads(out.read_text())) == {"machine", "trials", "design"}
    assert main(["bench", "--what", "trials", "--hz", "100"]) == 2
    seen.clear()
    assert main(["bench", "--what", "trials", "--engine", "both"]) == 0  # both engines, in one run
    assert seen["trials"][2] == ("pybullet", "mujoco")
    # The design benchmarks run with the quasi-static index asked (force_margin costs an LP per design).
    seen.clear()
    assert main(["bench", "--what", "design", "--quality", "force_margin"]) == 0
    assert seen == {"design": (False, "force_margin")}
    # PPO's training rate on the engines asked.
    from scoop_gym.agents.rl import throughput

    monkeypatch.setattr(throughput, "run", lambda quick, engines: seen.update(rl=(quick, engines)) or {"ppo": []})
    seen.clear()
    assert main(["bench", "--what", "rl", "--quick", "--engine", "both", "--out", str(out)]) == 0
    assert seen == {"rl": (True, ("pybullet", "mujoco"))}
    assert set(json.loads(out.read_text())) == {"machine", "rl"}


def test_validate_measures_memory_over_resets_and_asks_for_the_solver_given(tmp_path, monkeypatch, capsys):
    import scoop_gym.validation as validation
    from scoop_gym.sim.settings import PHYSICS_V1

    out = tmp_path / "validate.json"
    assert main(["validate", "--what", "memory", "--resets", "3", "--out", str(out)]) == 0
    assert json.loads(out.read_text())["memory"]["resets"] == 3
    seen = []

    def agreement(settings, trials, workers, progress, engine):
        seen.append((settings, trials, workers, engine))
        return {"trials": 1, "agreement": 1.0, "successes": 0, "reference_successes": 0, "seconds": 0.0,
                "reference_seconds": 0.0}

    monkeypatch.setattr(validation, "solver_agreement", agreement)
    assert main(["validate", "--what", "solver", "--hz", "240", "--cone-friction", "--trials", "2",
                 "--workers", "1"]) == 0
    assert seen == [(PHYSICS_V1, 2, 1, "pybullet")]
    assert "240 Hz, 50 iterations, friction cone" in capsys.readouterr().out
    assert main(["validate", "--what", "solver", "--engine", "mujoco", "--workers", "1"]) == 0
    assert seen[-1][3] == "mujoco"  # MuJoCo against its own 4x finer step
    assert main(["validate", "--what", "speed"]) == 2
