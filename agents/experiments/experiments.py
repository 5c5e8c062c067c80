"""The three experiments of the method on objects in neither the training nor the design set (issue 4).

Each takes a trained selector, the dataset it was trained on and a dataset of new scenes (``scoop-gym collect``
on the ``novel`` objects, same hand and scoops), and writes ``report.md``, ``result.json`` and ``result.png``:

* **Exp 1** — three prototypical novel objects (sphere, cylinder, box) × the catalog: each scoop's measured
  success (all trials of the object's scenes, ≥ 10 asked) beside the CNN's predicted success; does the CNN's top
  pick (the scoop with the best mean prediction over the object's scenes) succeed most?
* **Exp 2** — every novel object on the SSG: the scoop the CNN selects per scene against the original scoop
  (OS) on the same scenes and trials, per object and overall.
* **Exp 3** — the same objects on the SoftHand: the selected scoop against no scoop, where the no-scoop grasp
  starts from a hand pose ``[x, y, z, γ]`` optimized per object on separate search scenes
  (:mod:`.no_scoop`) and runs on the test scenes with the same seeds as the scoops' trials.

Rates come with 95 % Wilson intervals over trials. The selected scoop's measured rate per scene is the dataset's
label of that scoop on that scene (``trials`` trials seeded ``seed + t``).
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from scoop_gym.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text
from scoop_gym.objects import get_object
from scoop_gym.provenance import LEGACY_STAMP, result_stamp
from scoop_gym.stats import wilson_interval

from ..design.runner import SEED_SCHEME
from ..selector.data import ENTRIES_FILE, Dataset, read_entries

PROTOTYPES = ("novel_sphere", "novel_cylinder", "novel_box")
MIN_TRIALS_EXP1 = 10


@dataclass(frozen=True)
class Scenes:
    """The un-augmented scenes of a dataset with the selector's view of them."""

    rows: list[dict]  # entries.jsonl rows, in the dataset's (key) order
    objects: np.ndarray  # (m,) names
    successes: np.ndarray  # (m, N) successful trials per scoop
    trials: int  # per scoop and scene
    predicted: np.ndarray  # (m, N) the CNN's predicted success
    picks: np.ndarray  # (m,) the CNN's pick


def selector_scenes(model, test: Dataset, folder: str | Path) -> Scenes:
    """The test scenes (one grid each, not the augmented copies) and the CNN's predictions on them."""
    from ..selector.predict import predict

    rows = sorted(read_entries(Path(folder) / ENTRIES_FILE), key=lambda row: row["key"])
    keep = ~test.augmented
    if len(rows) != int(keep.sum()):
        raise ValueError(f"{folder}: {len(rows)} entries but {int(keep.sum())} scene grids")
    trials = {int(r["trials"]) for r in rows}
    if len(trials) != 1:
        raise ValueError(f"{folder}: scenes measured with different trial counts {sorted(trials)}")
    predicted = predict(model, test.X[keep])
    successes = np.array([r["successes"] for r in rows], dtype=int)
    return Scenes(rows, test.objects[keep], successes, trials.pop(), predicted, predicted.argmax(axis=1))


def _rate(k: float, n: int) -> dict:
    lo, hi = wilson_interval(k, n)
    lo, hi = max(0.0, float(lo)), min(1.0, float(hi))  # the bounds' round-off can leave [0, 1] by 1e-17
    return {"successes": int(k), "trials": int(n), "rate": float(k / n) if n else float("nan"), "ci95": [lo, hi]}


def _fmt(r: dict) -> str:
    return f"{r['rate']:.0%} [{r['ci95'][0]:.0%}, {r['ci95'][1]:.0%}] ({r['successes']}/{r['trials']})"


def _check(model_scoops, train: Dataset, test: Dataset) -> None:
    if train.hand != test.hand or train.scoops != test.scoops:
        raise ValueError(f"train and test datasets differ: {train.hand} {train.scoops} vs {test.hand} {test.scoops}")
    if model_scoops is not None and list(model_scoops) != test.scoops:
        raise ValueError(f"the selector predicts {list(model_scoops)}, the test data has {test.scoops}")


# -- Exp 1 -------------------------------------------------------------------------------------------
def exp1(model, train: Dataset, test: Dataset, folder: str | Path, objects=PROTOTYPES,
         model_scoops=None) -> dict:
    """Measured against predicted success per scoop on the prototypical objects (module doc)."""
    _check(model_scoops, train, test)
    sc = selector_scenes(model, test, folder)
    missing = [o for o in objects if o not in set(sc.objects)]
    if missing:
        raise ValueError(f"Exp 1: the test data has no scenes of {missing}; it has {sorted(set(sc.objects))}")
    per_object = {}
    for name in objects:
        m = sc.objects == name
        n = int(m.sum()) * sc.trials
        if n < MIN_TRIALS_EXP1:
            raise ValueError(f"Exp 1 asks for >= {MIN_TRIALS_EXP1} trials per scoop; {name} has {n} "
                             f"({int(m.sum())} scenes x {sc.trials}): collect more --entries or --trials")
        measured = {s: _rate(sc.successes[m, j].sum(), n) for j, s in enumerate(test.scoops)}
        predicted = {s: float(sc.predicted[m, j].mean()) for j, s in enumerate(test.scoops)}
        top = max(test.scoops, key=lambda s: predicted[s])
        best_rate = max(r["rate"] for r in measured.values())
        per_object[name] = {"scenes": int(m.sum()), "measured": measured, "predicted": predicted,
                            "top_pick": top, "best_measured": [s for s in test.scoops
                                                               if measured[s]["rate"] >= best_rate - 1e-9],
                            "top_pick_succeeds_most": bool(measured[top]["rate"] >= best_rate - 1e-9)}
    agree = sum(r["top_pick_succeeds_most"] for r in per_object.values())
    return {"experiment": 1, "hand": test.hand, "scoops": test.scoops, "trials_per_scene": sc.trials,
            "per_object": per_object, "top_pick_succeeds_most": f"{agree}/{len(per_object)}"}


def exp1_report(result: dict) -> str:
    scoops = result["scoops"]
    lines = [f"# Exp 1 — predicted against measured success, {result['hand']}", "",
             f"Each scoop's measured success over every trial of the object's scenes "
             f"({result['trials_per_scene']} per scene), with the CNN's mean predicted success in brackets. "
             f"The CNN's top pick succeeds most on {result['top_pick_succeeds_most']} objects.", "",
             "| object | " + " | ".join(scoops) + " | CNN's top pick | measured best | top pick best |",
             "|---|" + "---|" * len(scoops) + "---|---|---|"]
    for name, r in result["per_object"].items():
        cells = [f"{_fmt(r['measured'][s])} ({r['predicted'][s]:.0%})" for s in scoops]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {r['top_pick']} | {', '.join(r['best_measured'])} | "
                     f"{'yes' if r['top_pick_succeeds_most'] else 'no'} |")
    return "\n".join(lines) + "\n"


# -- Exp 2 and Exp 3: the selected scoop against a reference on the same scenes ----------------------
def _versus(sc: Scenes, scoops: list[str], reference_successes: np.ndarray, reference: str,
            reference_trials: int) -> dict:
    """Per object and overall: the CNN's scoop (per scene) against the reference's successes per scene."""
    chosen = sc.successes[np.arange(len(sc.picks)), sc.picks]
    per_object = {}
    for name in dict.fromkeys(sc.objects.tolist()):
        m = sc.objects == name
        per_object[name] = {"scenes": int(m.sum()),
                            "selected": _rate(chosen[m].sum(), int(m.sum()) * sc.trials),
                            "reference": _rate(reference_successes[m].sum(), int(m.sum()) * reference_trials),
                            "picks": {s: int((sc.picks[m] == j).sum()) for j, s in enumerate(scoops)}}
    return {"reference": reference, "per_object": per_object,
            "overall": {"selected": _rate(chosen.sum(), len(chosen) * sc.trials),
                        "reference": _rate(reference_successes.sum(), len(chosen) * reference_trials)},
            "picks": {s: int((sc.picks == j).sum()) for j, s in enumerate(scoops)}}


def exp2(model, train: Dataset, test: Dataset, folder: str | Path, reference: str = "OS",
         model_scoops=None) -> dict:
    """The selected scoop against the original scoop on every test object (module doc)."""
    _check(model_scoops, train, test)
    if reference not in test.scoops:
        raise ValueError(f"Exp 2: the reference scoop {reference!r} is not among the test scoops {test.scoops}")
    sc = selector_scenes(model, test, folder)
    j = test.scoops.index(reference)
    return {"experiment": 2, "hand": test.hand, "scoops": test.scoops, "trials_per_scene": sc.trials,
            **_versus(sc, test.scoops, sc.successes[:, j], reference, sc.trials)}


def exp3(model, train: Dataset, test: Dataset, folder: str | Path, out: str | Path, search=None,
         workers: int = 1, progress: bool = False, model_scoops=None) -> dict:
    """The selected scoop against no scoop from an optimized hand pose (module doc).

    The pose search and the no-scoop test trials are logged under ``out`` (``poses.json``,
    ``no-scoop.trials.jsonl``) and resume.
    """
    from scoop_gym.control.pose_grasp import HandPose
    from scoop_gym.trials import run_logged

    from .no_scoop import PoseSearchSettings, optimize_pose, pose_trials

    _check(model_scoops, train, test)
    # The no-scoop side runs on the engine that measured the test scenes' scoops.
    engine = test.settings.get("engine", "pybullet")
    search = replace(search or PoseSearchSettings(), engine=engine)
    out = Path(out)
    sc = selector_scenes(model, test, folder)
    names = list(dict.fromkeys(sc.objects.tolist()))
    specs = {n: get_object(n) for n in names}
    poses_path = out / "poses.json"
    stored = json.loads(poses_path.read_text(encoding="utf-8")) if poses_path.is_file() else None
    # The cached poses are reused only if searched with the same settings, draws, physics and dependencies.
    stamp = {"hand": test.hand, "settings": vars(search), **result_stamp(engine), "seed_scheme": SEED_SCHEME}
    if stored is not None and all(stored.get(k, LEGACY_STAMP.get(k)) == v for k, v in stamp.items()) \
            and sorted(stored["poses"]) == sorted(names):
        found = stored["poses"]
    else:
        results = optimize_pose(test.hand, [specs[n] for n in names], search, workers=workers, progress=progress)
        found = {r.object: r.to_dict() for r in results}
        atomic_write_json(poses_path, {**stamp, "poses": found})
    poses = {n: HandPose(**found[n]["pose"]) for n in names}
    trial_specs = pose_trials(test.hand, poses, sc.rows, specs, sc.trials, engine=engine)
    outcomes = run_logged(trial_specs, out / "no-scoop.trials.jsonl", workers=workers, progress=progress,
                          desc=f"{test.hand} no scoop")
    ok = np.array([o.success for o in outcomes], dtype=int).reshape(len(sc.rows), sc.trials).sum(axis=1)
    failures: dict[str, int] = {}
    for o in outcomes:
        if not o.success:
            failures[o.failure_reason] = failures.get(o.failure_reason, 0) + 1
    result = {"experiment": 3, "hand": test.hand, "scoops": test.scoops, "trials_per_scene": sc.trials,
              **_versus(sc, test.scoops, ok, "no scoop (optimized pose)", sc.trials),
              "poses": found, "pose_search": vars(search), "no_scoop_failures": failures}
    return result


def versus_report(result: dict) -> str:
    n = result["experiment"]
    ref = result["reference"]
    what = "the original scoop" if n == 2 else "no scoop, grasping from a hand pose optimized per object"
    ov = result["overall"]
    lines = [f"# Exp {n} — the selected scoop against {ref}, {result['hand']}", "",
             f"Per scene the CNN picks one of {', '.join(result['scoops'])}; its measured success on that scene is "
             f"set against {what}, on the same scenes and trial seeds ({result['trials_per_scene']} trials per "
             "scene). 95 % Wilson intervals.", "",
             f"**Overall: selected {_fmt(ov['selected'])} against {ref} {_fmt(ov['reference'])}.**", "",
             "| object | scenes | selected | " + ref + " | picks |", "|---|---|---|---|---|"]
    for name, r in result["per_object"].items():
        picks = ", ".join(f"{s}×{k}" for s, k in r["picks"].items() if k)
        lines.append(f"| {name} | {r['scenes']} | {_fmt(r['selected'])} | {_fmt(r['reference'])} | {picks} |")
    if n == 3:
        lines += ["", "No-scoop hand poses (x, y toward the wall / along it from the object's centre, z above its "
                      "top, mm; γ from the wall-facing orientation, deg) and their search success:", "",
                  "| object | x | y | z | γ | search success | draws rejected at the wall |",
                  "|---|---|---|---|---|---|---|"]
        for name, p in result["poses"].items():
            q = p["pose"]
            lines.append(f"| {name} | {q['x'] * 1e3:.0f} | {q['y'] * 1e3:.0f} | {q['z'] * 1e3:.0f} | "
                         f"{math.degrees(q['yaw']):.0f} | {p['successes']}/{p['trials']} | "
                         f"{p['discarded']} |")
        fails = ", ".join(f"{k} {v}" for k, v in sorted(result["no_scoop_failures"].items(), key=lambda kv: -kv[1]))
        lines += ["", f"No-scoop failures on the test scenes: {fails or 'none'}."]
    return "\n".join(lines) + "\n"


# -- plots --------------------------------------------------------------------------------------------
def _figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height))
    FigureCanvasAgg(fig)
    return fig


def _png(fig) -> bytes:
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return buf.getvalue()


def _err(rates: list[dict]) -> np.ndarray:
    return np.array([[r["rate"] - r["ci95"][0] for r in rates], [r["ci95"][1] - r["rate"] for r in rates]])


def exp1_png(result: dict) -> bytes:
    scoops, objects = result["scoops"], list(result["per_object"])
    fig = _figure(3.2 * len(objects), 2.8)
    x = np.arange(len(scoops))
    for i, name in enumerate(objects):
        r = result["per_object"][name]
        ax = fig.add_subplot(1, len(objects), i + 1)
        measured = [r["measured"][s] for s in scoops]
        ax.bar(x - 0.2, [m["rate"] for m in measured], 0.4, yerr=_err(measured), capsize=2, label="measured")
        ax.bar(x + 0.2, [r["predicted"][s] for s in scoops], 0.4, label="CNN")
        ax.set_xticks(x, scoops, fontsize=8)
        ax.set_ylim(0, 1.05)
        ax.set_title(f"{name} (top pick {r['top_pick']})", fontsize=9)
        if i == 0:
            ax.set_ylabel("success")
            ax.legend(fontsize=7)
    return _png(fig)


def versus_png(result: dict) -> bytes:
    objects = list(result["per_object"])
    labels = [*objects, "overall"]
    sel = [result["per_object"][o]["selected"] for o in objects] + [result["overall"]["selected"]]
    ref = [result["per_object"][o]["reference"] for o in objects] + [result["overall"]["reference"]]
    fig = _figure(max(6.0, 0.75 * len(labels)), 3.2)
    ax = fig.add_subplot(1, 1, 1)
    x = np.arange(len(labels))
    ax.bar(x - 0.2, [r["rate"] for r in sel], 0.4, yerr=_err(sel), capsize=2, label="selected scoop")
    ax.bar(x + 0.2, [r["rate"] for r in ref], 0.4, yerr=_err(ref), capsize=2, label=result["reference"])
    ax.set_xticks(x, labels, rotation=35, ha="right", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success (95 % CI)")
    ax.set_title(f"Exp {result['experiment']}: {result['hand']}, selected scoop vs {result['reference']}", fontsize=9)
    ax.legend(fontsize=7)
    return _png(fig)


def write(result: dict, out: str | Path) -> Path:
    """``report.md``, ``result.json`` and ``result.png`` of an experiment into ``out``."""
    out = Path(out)
    if result["experiment"] == 1:
        md, png = exp1_report(result), exp1_png(result)
    else:
        md, png = versus_report(result), versus_png(result)
    atomic_write_json(out / "result.json", result)
    atomic_write_text(out / "report.md", md)
    atomic_write_bytes(out / "result.png", png)
    return out / "report.md"
