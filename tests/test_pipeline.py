"""The whole chain on tiny budgets: every step runs and the report ties them together."""

from __future__ import annotations

from scoop_gym.agents.pipeline import PipelineBudget, run_pipeline
from scoop_gym.agents.selector.train import load_checkpoint

TINY = PipelineBudget(design_pairs=4, orientations=1, train_scenes=1, train_trials=1, augment=1, epochs=2,
                      patience=2, novel_scenes=1, novel_trials=1)


def test_pipeline_runs_every_step_and_resumes(tmp_path):
    result = run_pipeline("ssg", tmp_path, seed=0, workers=1, progress=False, budget=TINY)
    assert result["pairs"] == 4 and result["k"] >= 1
    for path in ("design/designs.jsonl", "design/catalog/catalog.json", "data/entries.jsonl", "selector.pt",
                 "selector.png", "novel-data/entries.jsonl", "novel-data/selection/selection.md",
                 "novel-data/selection/selection.json",
                 "novel-data/exp2/report.md", "novel-data/exp2/result.png", "report.md"):
        assert (tmp_path / path).is_file(), path
    _, meta = load_checkpoint(tmp_path / "selector.pt")
    assert meta["scoop_names"][-1] == "OS"  # the catalog's scoops, then the original
    selection = result["selection"]
    assert selection["test_scenes"] == 10 and selection["versus_reference"]["reference"] == "OS"
    report = (tmp_path / "report.md").read_text()
    for step in ("design", "cluster", "collect", "train", "select", "experiments"):
        assert f"| {step} |" in report
    # One trial per novel scene is too few for Exp 1; Exp 2 sets the selected scoop against OS on those scenes.
    assert "Exp 1 skipped" in report and set(result["experiments"]) == {"exp2"}
    exp2 = result["experiments"]["exp2"]
    assert exp2["overall"]["reference"]["trials"] == 10
    assert exp2["overall"]["reference"]["rate"] == selection["versus_reference"]["reference_scoop"]["success"]
    again = run_pipeline("ssg", tmp_path, seed=0, workers=1, progress=False, budget=TINY)
    assert again["selection"] == selection  # resumed from the logs: the same figures
