"""The sensitivity study of the stated parameters: every stated value of docs/modelling.md is varied, every
conclusion is measured with an interval and labelled, the page is rendered from the results file, and a rerun
resumes instead of measuring again."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from scoop_gym.agents.sensitivity import CONCLUSIONS, PARAMETERS, parameter
from scoop_gym.agents.sensitivity.report import page, render

from scoop_gym.hands import HANDS
from scoop_gym.scene.scene import Randomization

ROOT = Path(__file__).resolve().parents[1]


def _modelling_table() -> list[str]:
    text = (ROOT / "docs" / "modelling.md").read_text()
    section = text.split("## Stated values and their plausible ranges", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^\| `([^`]+)` \|", section, flags=re.M)


def test_the_study_varies_every_stated_parameter_the_modelling_page_lists():
    assert _modelling_table() == [p.name for p in PARAMETERS]


def test_each_parameter_at_its_default_is_the_shipped_model_and_elsewhere_changes_it():
    for p in PARAMETERS:
        default = p.apply(p.default)
        assert default.hands == {name: HANDS[name] for name in default.hands}, p.name
        assert default.randomization == Randomization(), p.name
        for value in p.values:
            if value == p.default:
                continue
            moved = p.apply(value)
            changed = {h for h in moved.hands if moved.hands[h] != HANDS[h]}
            assert changed == set(p.hands) or moved.randomization != Randomization(), (p.name, value)
    assert parameter("ssg.open_tilt").apply(1.4).hands["ssg"].fingers[0].base_rpy == (0.0, -1.4, 0.0)
    with pytest.raises(ValueError, match="unknown stated parameter"):
        parameter("ssg.tilt")


@pytest.fixture(scope="module")
def quick_study(tmp_path_factory):
    from scoop_gym.cli import main

    out = tmp_path_factory.mktemp("sensitivity") / "quick.json"
    args = ["validate", "--what", "sensitivity", "--quick", "--workers", "2", "--out", str(out)]
    assert main(args) == 0
    return out, args


def test_the_quick_study_covers_every_parameter_and_conclusion_with_intervals_and_labels(quick_study):
    out, _ = quick_study
    result = json.loads(out.read_text())
    assert result["engine"] == "mujoco" and result["quick"] and result["physics_version"] >= 5
    assert {r["parameter"] for r in result["rows"]} == {p.name for p in PARAMETERS}
    for p in PARAMETERS:
        rows = [r for r in result["rows"] if r["parameter"] == p.name]
        assert {r["value"] for r in rows} == set(p.values), p.name
        mine = {c for c, (hand, _) in CONCLUSIONS.items() if hand in p.hands}
        assert {r["conclusion"] for r in rows} == mine, p.name
    for r in result["rows"]:
        assert {"parameter", "unit", "value", "default", "conclusion", "estimate", "low", "high"} <= set(r)
        if r["estimate"] is not None and r["low"] is not None:
            assert r["low"] - 1e-9 <= r["estimate"] <= r["high"] + 1e-9 or r["conclusion"].endswith("_rho")
    assert set(result["labels"]) == set(CONCLUSIONS)
    assert all(lab["label"] in ("robust", "depends", "inconclusive") for lab in result["labels"].values())
    for name in result["plots"].values():
        assert (out.parent / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(result["flat_directions"]) == {"ssg", "softhand"}
    assert set(result["flat_directions"]["ssg"]["parameters"]) == {"dx", "dy", "length", "width", "gamma_s",
                                                                    "gamma_h"}


def test_the_page_is_the_results_file_rendered(quick_study):
    out, _ = quick_study
    result = json.loads(out.read_text())
    assert out.with_suffix(".md").read_text() == page(result)
    text = render(result)
    for p in PARAMETERS:
        assert f"`{p.name}`" in text
    for lab in result["labels"].values():
        assert lab["label"] in text


def test_a_rerun_resumes_without_measuring_again(quick_study, monkeypatch):
    from scoop_gym.agents.sensitivity import measure

    from scoop_gym.cli import main

    out, args = quick_study
    before = out.with_name(out.name + "l").read_text()

    def no_table(*a, **k):
        raise AssertionError("a measured setting ran again")

    monkeypatch.setattr(measure, "table_conclusion", no_table)
    assert main(args) == 0
    assert out.with_name(out.name + "l").read_text() == before


def test_the_docs_page_is_the_committed_results_rendered():
    import importlib.util

    path = ROOT / "scripts" / "sensitivity_page.py"
    spec = importlib.util.spec_from_file_location("sensitivity_page", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    result = json.loads((ROOT / "docs" / "sensitivity" / "results.json").read_text())
    assert not result["quick"] and {p["name"] for p in result["parameters"]} == {p.name for p in PARAMETERS}
    for name in result["plots"].values():
        assert (ROOT / "docs" / "sensitivity" / name).is_file()
    assert (ROOT / "docs" / "sensitivity.md").read_text() == module.build()
