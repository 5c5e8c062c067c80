"""The whole method in one call: design → cluster → collect → train the selector → select on novel objects.

``run_pipeline(hand, out, quick)`` writes, under ``out``:

* ``design/`` — the design run (``designs.jsonl``) and ``design/catalog/`` (the GMM catalog, STLs, plots);
* ``data/`` — selector training data on the ``training`` objects, labelled for the catalog plus the hand's
  original (OS on the SSG, no scoop on the SoftHand);
* ``selector.pt`` (+ ``selector.png``, the learning curve);
* ``novel-data/`` — the ``novel`` objects' scenes labelled the same way, ``novel-data/selection/`` (the
  selector against the baselines) and the experiments (:mod:`scoop_gym.agents.experiments`):
  ``novel-data/exp1/`` (predicted against measured success on the sphere, cylinder and box) and
  ``novel-data/exp2/`` (SSG: selected against the original scoop) or ``novel-data/exp3/`` (SoftHand: selected
  against no scoop from an optimized hand pose);
* ``report.md`` — what each step found, with links.

Every step resumes or is deterministic, so re-running the same call finishes a killed one. ``quick`` shrinks
every budget (60 design pairs, 3 scenes per training object, short training) to finish in a few minutes on 2
cores; the full run is the documented one (300 pairs, 10 scenes per object).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from scoop_gym.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text
from scoop_gym.design import NO_SCOOP_NAME, ORIGINAL_SCOOP, check_hand
from scoop_gym.objects import resolve_objects


@dataclass(frozen=True)
class PipelineBudget:
    """Sizes of each step."""

    design_pairs: int | None  # None: all pairs of the design set
    orientations: int
    train_scenes: int
    train_trials: int
    augment: int
    epochs: int
    patience: int
    novel_scenes: int
    novel_trials: int
    pose_candidates: int = 24  # Exp 3's no-scoop pose search, per object
    pose_trials: int = 3


QUICK = PipelineBudget(design_pairs=60, orientations=2, train_scenes=3, train_trials=2, augment=1, epochs=40,
                       patience=8, novel_scenes=2, novel_trials=5, pose_candidates=8, pose_trials=2)
FULL = PipelineBudget(design_pairs=None, orientations=6, train_scenes=10, train_trials=3, augment=2, epochs=200,
                      patience=15, novel_scenes=3, novel_trials=5)


def run_pipeline(hand: str, out: str | Path, quick: bool = False, seed: int = 0, workers: int = 2,
                 progress: bool = True, budget: PipelineBudget | None = None, engine: str = "pybullet") -> dict:
    """Run every step for ``hand`` into ``out``; returns the figures of the report.

    ``budget`` overrides the sizes of ``quick`` (:data:`QUICK`) or the full run (:data:`FULL`). ``engine`` is
    the physics engine of every dynamic step (the datasets' trials and Exp 3's); the design and clustering are
    quasi-static.
    """
    from scoop_gym.agents.cluster import run_cluster
    from scoop_gym.agents.design.runner import DesignSettings, run_design
    from scoop_gym.agents.selector.collect import CollectSettings, collect
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.evaluate import evaluate_selection, report
    from scoop_gym.agents.selector.train import fit_report, learning_curve_png, save_checkpoint, train_selector

    hand = check_hand(hand)
    original = ORIGINAL_SCOOP[hand] or NO_SCOOP_NAME  # OS on the SSG, no scoop on the SoftHand
    budget = budget or (QUICK if quick else FULL)
    out = Path(out)
    times: dict[str, float] = {}

    def step(name):
        if progress:
            print(f"[{name}]", flush=True)
        times[name] = time.perf_counter()

    def done(name):
        times[name] = time.perf_counter() - times[name]

    step("design")
    rows = run_design(DesignSettings(hand=hand, seed=seed, orientations=budget.orientations),
                      resolve_objects("design"), out / "design", workers=workers, progress=progress,
                      limit=budget.design_pairs)
    done("design")
    step("cluster")
    clustered = run_cluster(out / "design", seed=seed)
    done("cluster")
    scoops = f"{clustered.files['catalog']},{original}"
    step("collect")
    collect(CollectSettings(hand=hand, scoops=scoops, objects="training", entries_per_object=budget.train_scenes,
                            trials=budget.train_trials, augment=budget.augment, seed=seed, engine=engine),
            out / "data", workers=workers, progress=progress)
    done("collect")
    step("train")
    data = load_dataset(out / "data")
    fit = train_selector(data.X, data.Y, groups=data.groups, seed=seed, epochs=budget.epochs,
                         patience=budget.patience, progress=progress)
    checkpoint = save_checkpoint(out / "selector.pt", fit.model,
                                 fit.meta(scoop_names=data.scoops, hand=hand, dataset=str(out / "data")))
    atomic_write_bytes(out / "selector.png", learning_curve_png(fit.history, f"{hand} selector"))
    done("train")
    step("novel")
    collect(CollectSettings(hand=hand, scoops=scoops, objects="novel", entries_per_object=budget.novel_scenes,
                            trials=budget.novel_trials, augment=0, seed=seed + 1, engine=engine),
            out / "novel-data", workers=workers, progress=progress)
    result = evaluate_selection(fit.model, data, load_dataset(out / "novel-data"), reference=original)
    selection_md = report(result)
    atomic_write_json(out / "novel-data" / "selection" / "selection.json", result)  # as evaluate-selector writes
    atomic_write_text(out / "novel-data" / "selection" / "selection.md", selection_md)
    done("novel")
    step("experiments")
    experiments = _experiments(fit.model, data, out / "novel-data", budget, seed, workers, progress)
    done("experiments")

    feasible = sum(r["feasible"] for r in rows)
    lines = [f"# scoop_gym pipeline — {hand} ({'quick' if quick else 'full'}, {engine})", "",
             "| step | result | seconds |", "|---|---|---|",
             f"| design | {len(rows)} object–wall pairs, {feasible} feasible (`design/designs.jsonl`) "
             f"| {times['design']:.0f} |",
             f"| cluster | {clustered.result.describe_k()}: {', '.join(s.name for s in clustered.scoops)} "
             f"(`design/catalog/`) | {times['cluster']:.0f} |",
             f"| collect | {int(data.groups.max()) + 1} training scenes, {len(data.X)} grids, scoops "
             f"{', '.join(data.scoops)} (`data/`) | {times['collect']:.0f} |",
             f"| train | {fit_report(fit)} (`selector.pt`) | {times['train']:.0f} |",
             f"| select | {result['test_scenes']} novel scenes (`novel-data/selection/`) | {times['novel']:.0f} |",
             f"| experiments | {'; '.join(experiments['summary'])} | {times['experiments']:.0f} |",
             "", clustered.table, "", selection_md, *experiments["reports"]]
    atomic_write_text(out / "report.md", "\n".join(lines) + "\n")
    return {"hand": hand, "quick": quick, "engine": engine, "seconds": times, "pairs": len(rows),
            "k": clustered.result.k, "checkpoint": str(checkpoint), "selection": result,
            "experiments": experiments["results"]}


def _experiments(model, train, novel: Path, budget: PipelineBudget, seed: int, workers: int, progress: bool) -> dict:
    """Exp 1 (when the prototypes have the trials it asks for), then Exp 2 (SSG) or Exp 3 (SoftHand)."""
    from scoop_gym.agents.experiments import experiments as ex
    from scoop_gym.agents.experiments.no_scoop import PoseSearchSettings
    from scoop_gym.agents.selector.data import load_dataset

    test = load_dataset(novel)
    results, summary, reports = {}, [], []
    if budget.novel_scenes * budget.novel_trials >= ex.MIN_TRIALS_EXP1:
        r = ex.exp1(model, train, test, novel)
        ex.write(r, novel / "exp1")
        results["exp1"] = r
        summary.append(f"Exp 1: the CNN's top pick succeeds most on {r['top_pick_succeeds_most']} prototypes "
                       "(`novel-data/exp1/`)")
        reports.append(ex.exp1_report(r))
    else:
        summary.append(f"Exp 1 skipped: it asks for >= {ex.MIN_TRIALS_EXP1} trials per scoop and object")
    if test.hand == "ssg":
        r = ex.exp2(model, train, test, novel, reference="OS")
        name = "exp2"
    else:
        search = PoseSearchSettings(candidates=budget.pose_candidates, trials=budget.pose_trials, seed=seed)
        r = ex.exp3(model, train, test, novel, novel / "exp3", search=search, workers=workers, progress=progress)
        name = "exp3"
    ex.write(r, novel / name)
    results[name] = r
    sel, ref = r["overall"]["selected"], r["overall"]["reference"]
    summary.append(f"Exp {r['experiment']}: selected {sel['rate']:.0%} against {r['reference']} {ref['rate']:.0%} "
                   f"(`novel-data/{name}/`)")
    reports.append(ex.versus_report(r))
    return {"results": results, "summary": summary, "reports": reports}
