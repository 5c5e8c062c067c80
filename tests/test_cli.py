"""The ``scoop-gym`` command line, run as a user would (tiny budgets)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from collections import Counter

import pytest
import trimesh
from PIL import Image

from scoop_gym.cli import main
from scoop_gym.cli.common import parse_wall_angles

ROW_KEYS = {"hand", "scoop", "object", "trials", "successes", "success_rate", "failures", "mean_steps", "engine"}


def _cli(*args: str) -> subprocess.CompletedProcess:
    """Run the CLI in a fresh interpreter, as the console script does."""
    return subprocess.run([sys.executable, "-m", "scoop_gym.cli", *args], capture_output=True, text=True,
                          timeout=300)


def test_evaluate_writes_json_rows(tmp_path, capsys):
    out = tmp_path / "run" / "results.json"
    status = main(["evaluate", "--hand", "ssg", "--scoops", "OS,none", "--objects", "cracker_box",
                   "--trials", "2", "--seed", "0", "--wall-angles", "0.4", "--workers", "1",
                   "--out", str(out)])
    assert status == 0
    rows = json.loads(out.read_text())
    assert isinstance(rows, list) and len(rows) == 2
    assert {r["scoop"] for r in rows} == {"OS", "none"}
    # The trials themselves, as logged one line each: the rows must count them.
    logged = [json.loads(line)["outcome"] for line in (out.parent / "results.trials.jsonl").read_text().splitlines()]
    assert sorted((o["scoop"], o["seed"]) for o in logged) == [("OS", 0), ("OS", 1), ("none", 0), ("none", 1)]
    for r in rows:
        assert ROW_KEYS <= r.keys()
        assert r["hand"] == "ssg" and r["object"] == "cracker_box" and r["trials"] == 2
        mine = [o for o in logged if o["scoop"] == r["scoop"]]
        assert r["successes"] == sum(o["success"] for o in mine)
        assert r["success_rate"] == pytest.approx([0.0, 0.5, 1.0][r["successes"]])
        assert r["failures"] == dict(Counter(o["failure_reason"] for o in mine if not o["success"]))
    table = capsys.readouterr().out
    assert "cracker_box" in table and "mean" in table and "OS" in table
    assert not list(out.parent.glob("*.tmp")), "temporary file left behind"


def test_evaluate_runs_at_the_physics_rate_asked(tmp_path, capsys, monkeypatch):
    import scoop_gym.trials.run as trials
    from scoop_gym.sim.settings import PHYSICS_V1, SolverSettings

    seen = []
    real = trials.run_one
    monkeypatch.setattr(trials, "run_one", lambda spec: seen.append(spec.solver) or real(spec))
    args = ["evaluate", "--hand", "ssg", "--scoops", "OS", "--objects", "tea_box", "--trials", "1",
            "--wall-angles", "0.4", "--workers", "1"]
    assert main([*args, "--hz", "480", "--out", str(tmp_path / "480" / "results.json")]) == 0
    assert seen == [SolverSettings(1.0 / 480, 50, 12)]
    assert "at 480 Hz, 50 iterations" in capsys.readouterr().out
    assert main([*args, "--out", str(tmp_path / "default" / "results.json")]) == 0
    assert seen[-1] is None  # the env's own settings
    assert main([*args, "--hz", "240", "--cone-friction", "--out", str(tmp_path / "v1" / "results.json")]) == 0
    assert seen[-1] == PHYSICS_V1  # the physics of the figures measured before version 2
    assert "at 240 Hz, 50 iterations, friction cone" in capsys.readouterr().out


def test_unknown_scoop_exits_2_with_one_line(tmp_path):
    out = tmp_path / "results.json"
    proc = _cli("evaluate", "--hand", "ssg", "--scoops", "OS,9Z", "--objects", "cracker_box", "--trials", "1",
                "--workers", "1", "--out", str(out))
    assert proc.returncode == 2
    # PyBullet's C extension prints its build time on import; everything else is ours.
    lines = [ln for ln in proc.stderr.strip().splitlines() if not ln.startswith("pybullet build time")]
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("scoop-gym: error:") and "9Z" in lines[0]
    assert "Traceback" not in proc.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    "args",
    [
        ["evaluate", "--hand", "tripod", "--objects", "cracker_box"],
        ["evaluate", "--hand", "ssg", "--objects", "no_such_object", "--trials", "1"],
        ["evaluate", "--hand", "ssg", "--objects", "missing/set.yaml", "--trials", "1"],
        ["evaluate", "--hand", "ssg", "--objects", "cracker_box", "--trials", "0"],
        ["evaluate", "--hand", "ssg", "--objects", "cracker_box", "--wall-angles", "0,north"],
        ["evaluate", "--hand", "ssg", "--objects", "cracker_box", "--gap", "-0.01"],
        ["evaluate", "--hand", "ssg", "--objects", "cracker_box", "--hz", "100"],
        ["export-stl", "--scoop", "9Z"],
        ["export-stl", "--scoop", "none"],
        ["export-stl", "--scoop", "2B", "--hand", "ssg"],
        ["demo", "--hand", "ssg", "--scoop", "2B"],
        ["design", "--hand", "ssg", "--objects", "tea_box", "--optimizer", "anneal"],
        ["design", "--hand", "ssg", "--objects", "tea_box", "--population", "0"],
        ["design", "--hand", "ssg", "--objects", "tea_box", "--quality", "volume"],
        ["fidelity", "no/such/run"],
        ["bench", "--what", "speed"],
        ["bench", "--what", "design", "--quality", "volume"],
    ],
    ids=["hand", "object", "yaml", "trials", "angles", "gap", "hz", "stl-scoop", "stl-none", "stl-hand", "demo",
         "design-optimizer", "design-population", "design-quality", "fidelity-run",
         "bench-what", "bench-quality"],
)
def test_bad_input_exits_2(args, tmp_path, capsys):
    assert main([*args, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("scoop-gym: error:"), err


def test_wall_angles_parsing():
    assert parse_wall_angles(None) is None
    assert parse_wall_angles("4") == pytest.approx([0.0, math.pi / 2, math.pi, 3 * math.pi / 2])
    assert parse_wall_angles("0,0.8,1.6") == pytest.approx([0.0, 0.8, 1.6])
    assert parse_wall_angles("0.8") == pytest.approx([0.8])
    for bad in ("0", "", "a,b", "nan"):
        with pytest.raises(ValueError, match="wall angles"):
            parse_wall_angles(bad)


@pytest.mark.parametrize(("scoop", "hand"), [("1B", None), ("2B", None), ("OS", "ssg")])
def test_export_stl_is_watertight(tmp_path, scoop, hand):
    out = tmp_path / f"{scoop}.stl"
    args = ["export-stl", "--scoop", scoop, "--out", str(out)] + (["--hand", hand] if hand else [])
    assert main(args) == 0
    mesh = trimesh.load(out, file_type="stl", force="mesh")
    assert mesh.is_watertight and mesh.is_volume
    # millimetres: the plate's length is the part's extent along z plus the tab
    assert mesh.extents.max() > 40.0


def test_export_stl_from_catalog_json(tmp_path):
    from scoop_gym.design import CATALOGS, save_catalog

    catalog = save_catalog(tmp_path / "catalog.json", "softhand",
                           {"C0": CATALOGS["softhand"]["2A"], "C1": CATALOGS["softhand"]["2D"]})
    assert main(["export-stl", "--scoop", str(catalog), "--out", str(tmp_path / "x.stl")]) == 2  # which one?
    out = tmp_path / "c1.stl"
    assert main(["export-stl", "--scoop", str(catalog), "--name", "C1", "--out", str(out)]) == 0
    assert trimesh.load(out, file_type="stl", force="mesh").is_watertight


def test_demo_writes_a_gif(tmp_path, capsys):
    out = tmp_path / "demo"
    status = main(["demo", "--hand", "ssg", "--scoop", "OS", "--object", "cracker_box", "--wall-angle", "0.4",
                   "--seed", "0", "--every", "10", "--max-frames", "3", "--out", str(out)])
    assert status == 0
    gif = out / "grasp.gif"
    with Image.open(gif) as img:
        assert img.format == "GIF"
        assert 1 <= getattr(img, "n_frames", 1) <= 3  # Pillow merges identical frames
    assert len(list(out.glob("frame_*.png"))) == 3
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] or summary["failure_reason"]
    printed = capsys.readouterr().out
    assert "success" in printed or "failure" in printed


def test_version_names_the_physics_and_the_dependency_set(capsys):
    from scoop_gym import provenance
    from scoop_gym.sim.settings import PHYSICS_VERSION

    with pytest.raises(SystemExit) as end:
        main(["--version"])
    assert end.value.code == 0
    out = capsys.readouterr().out
    assert f"physics version {PHYSICS_VERSION}" in out and provenance.dependency_set_id() in out
