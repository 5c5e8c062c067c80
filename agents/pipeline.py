"""The whole method in one call: design → cluster → collect → train the selector → select on novel objects.

``run_pipeline(hand, out, quick)`` writes, under ``out``:

* ``design/`` — the design run (``designs.jsonl``) and ``design/catalog/`` (the GMM catalog, STLs, plots);
* ``data/`` — selector training data on the ``training`` objects, labelled for the catalog plus the hand's
  original (OS on the SSG, no scoop on the SoftHand);
* ``selector.pt`` (+ ``selector.png``, the learning curve);
* ``novel-data/`` — the ``novel`` objects' scenes labelled the same way, and ``novel-data/selection/``;
* ``report.md`` — what each step found, with links.

Every step resumes or is deterministic, so re-running the same call finishes a killed one. ``quick`` shrinks
every budget (60 design pairs, 3 scenes per training object, short training) to finish in a few minutes on 2
cores; the full run is the documented one (300 pairs, 10 scenes per object).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from scoop_gym.atomic import atomic_write_bytes, atomic_write_text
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


QUICK = PipelineBudget(design_pairs=60, orientations=2, train_scenes=3, train_trials=2, augment=1, epochs=40,
                       patience=8, novel_scenes=2, novel_trials=3)
FULL = PipelineBudget(design_pairs=None, orientations=6, train_scenes=10, train_trials=3, augment=2, epochs=200,
                      patience=15, novel_scenes=3, novel_trials=5)


def run_pipeline(hand: str, out: str | Path, quick: bool = False, seed: int = 0, workers: int = 2,
                 progress: bool = True, budget: PipelineBudget | None = None) -> dict:
    """Run every step for ``hand`` into ``out``; returns the figures of the report.

    ``budget`` overrides the sizes of ``quick`` (:data:`QUICK`) or the full run (:data:`FULL`).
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
                            trials=budget.train_trials, augment=budget.augment, seed=seed),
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
                            trials=budget.novel_trials, augment=0, seed=seed + 1),
            out / "novel-data", workers=workers, progress=progress)
    result = evaluate_selection(fit.model, data, load_dataset(out / "novel-data"), reference=original)
    selection_md = report(result)
    atomic_write_text(out / "novel-data" / "selection" / "selection.md", selection_md)
    done("novel")

    feasible = sum(r["feasible"] for r in rows)
    lines = [f"# scoop_gym pipeline — {hand} ({'quick' if quick else 'full'})", "",
             "| step | result | seconds |", "|---|---|---|",
             f"| design | {len(rows)} object–wall pairs, {feasible} feasible (`design/designs.jsonl`) "
             f"| {times['design']:.0f} |",
             f"| cluster | {clustered.result.describe_k()}: {', '.join(s.name for s in clustered.scoops)} "
             f"(`design/catalog/`) | {times['cluster']:.0f} |",
             f"| collect | {int(data.groups.max()) + 1} training scenes, {len(data.X)} grids, scoops "
             f"{', '.join(data.scoops)} (`data/`) | {times['collect']:.0f} |",
             f"| train | {fit_report(fit)} (`selector.pt`) | {times['train']:.0f} |",
             f"| select | {result['test_scenes']} novel scenes (`novel-data/selection/`) | {times['novel']:.0f} |",
             "", clustered.table, "", selection_md]
    atomic_write_text(out / "report.md", "\n".join(lines) + "\n")
    return {"hand": hand, "quick": quick, "seconds": times, "pairs": len(rows), "k": clustered.result.k,
            "checkpoint": str(checkpoint), "selection": result}
