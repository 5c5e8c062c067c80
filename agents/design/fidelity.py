"""How well does the quasi-static objective predict dynamic success? (SPEC §5, issue: fidelity study)

For a sample of the object–wall pairs of a design run, several designs per pair — the run's
winner, every catalog scoop of the hand, and a few uniformly random designs — are scored
both ways: quasi-statically (:class:`~scoop_gym.grasp.topgrasp.TopGraspEvaluator`) and by
``trials`` dynamic ScoopGrasp-v0 trials of the pair (object yaw 0, wall at γc, the env's
randomization; trial k seeded ``seed + k`` for every design, so designs of a pair meet the
same scenes). γh is set so that the plate is parallel to the wall, as the controller does.

Reported: Spearman's rank correlation of objective and of GII with the success rate over all
combinations and within pairs, success of quasi-statically feasible against infeasible
designs, and the success of each design source.

**Selection and held-out halves.** An objective chosen because it correlates best on some pairs
must be confirmed on others. The study's pairs are split by object, deterministically: objects in
the order of their first pair, alternately to the *selection* half and the *held-out* half (all
pairs of an object on one side, so the held-out half has objects the choice never saw). The split
is recorded in ``fidelity.json`` (``summary.split``). Each quality index's feasible-only Spearman ρ
is reported on both halves (``spearman_feasible_by_index_split``); the objective the study scored
(``quality`` + the alignment term, ``summary.quality``) has its feasible-only ρ on the held-out
half as ``spearman_objective_success_feasible`` and on the selection half beside it
(``spearman_objective_success_feasible_selection``). Choose an index on the selection half, then
quote its held-out value.
"""

from __future__ import annotations

import json
import os
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scoop_gym.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text
from scoop_gym.design import CATALOGS
from scoop_gym.design.space import SPACE_DIM, from_unit_cube, scoop_of
from scoop_gym.grasp.quality import DEFAULT_QUALITY, QUALITY_METRICS
from scoop_gym.grasp.topgrasp import TopGraspEvaluator
from scoop_gym.objects import resolve_objects
from scoop_gym.stats import spearman
from scoop_gym.trials import TrialSpec, run_logged

from .runner import DESIGNS_FILE, read_designs


@dataclass(frozen=True)
class Combination:
    """One design on one pair, scored both ways."""

    pair: str
    object: str
    wall_angle: float
    source: str  # "designed", a catalog name, or "random-<k>"
    design: dict
    feasible: bool
    objective: float
    gii: float
    successes: int
    trials: int
    indices: dict  # every quasi-static quality index of QUALITY_METRICS, and the plate's and fingers' contact counts
    quality: float | None = None  # the index the objective used (None: GII, as before it was recorded)

    @property
    def success_rate(self) -> float:
        return self.successes / self.trials


def _mean(values) -> float | None:
    values = list(values)
    return float(np.mean(values)) if values else None


def split_pairs(combos: list[Combination]) -> dict:
    """The deterministic selection / held-out split of the study's pairs (see the module doc).

    Returns ``{"rule", "selection": [pair names], "held_out": [pair names]}``, names in first-seen order.
    """
    objects: list[str] = []
    pairs: dict[str, str] = {}
    for c in combos:
        if c.object not in objects:
            objects.append(c.object)
        pairs.setdefault(c.pair, c.object)
    side = {name: ("selection" if i % 2 == 0 else "held_out") for i, name in enumerate(objects)}
    return {"rule": "objects in order of their first pair, alternately to selection and held_out",
            "selection": [p for p, o in pairs.items() if side[o] == "selection"],
            "held_out": [p for p, o in pairs.items() if side[o] == "held_out"]}


def run_fidelity(run_dir: str | os.PathLike, pairs: int = 50, random_designs: int = 2, trials: int = 5,
                 seed: int = 0, workers: int = 1, progress: bool = False, out: str | os.PathLike | None = None,
                 objects: str = "design", quality: str | None = None, engine: str = "pybullet") -> dict:
    """Score designs of ``pairs`` pairs of the run in ``run_dir`` both ways; writes ``OUT/fidelity.*``.

    Args:
        run_dir: a design run folder (``designs.jsonl``).
        pairs: pairs sampled evenly over the run's rows (in pair order).
        random_designs: uniformly random designs added per pair.
        trials: dynamic trials per combination.
        seed: seed of trial 0 and of the random designs.
        workers: processes for the trials.
        progress: show a progress bar.
        out: output folder (default ``RUN/fidelity``); trials are logged there and resume.
        objects: where the run's objects are looked up by name (a set name or YAML).
        quality: the index of the objective scored (a name in ``QUALITY_METRICS``; default: the run's own,
            ``gii`` for runs that do not record it).
        engine: the physics engine of the dynamic trials (``"pybullet"`` or ``"mujoco"``); the summary records
            it, and the trial log's keys keep the engines apart.

    Returns:
        The summary (also in ``fidelity.json``).
    """
    run = Path(run_dir)
    if not (run / DESIGNS_FILE).is_file():
        raise FileNotFoundError(f"no {DESIGNS_FILE} in design run folder {str(run)!r}")
    rows = sorted(read_designs(run / DESIGNS_FILE), key=lambda r: r["index"])
    if not rows:
        raise ValueError(f"{run}: no designs.jsonl rows to study")
    if pairs < 1 or trials < 1 or random_designs < 0:
        raise ValueError("pairs and trials must be >= 1 and random_designs >= 0")
    hand = rows[0]["hand"]
    quality = quality if quality is not None else rows[0].get("quality", DEFAULT_QUALITY)
    if quality not in QUALITY_METRICS:
        raise ValueError(f"unknown quality {quality!r}; valid: {', '.join(QUALITY_METRICS)}")
    by_name = {o.name: o for o in resolve_objects(objects)}
    chosen = [rows[i] for i in np.unique(np.linspace(0, len(rows) - 1, min(pairs, len(rows))).round().astype(int))]
    rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
    out = Path(out) if out is not None else run / "fidelity"
    out.mkdir(parents=True, exist_ok=True)

    plans = []  # (row, source, design vector with aligned gamma_h)
    for row in chosen:
        gamma_c = row["wall_angle"]
        designed = np.array([row[k] for k in ("dx", "dy", "length", "width", "gamma_s")])
        candidates = [("designed", designed)]
        candidates += [(name, d.to_vector()) for name, d in CATALOGS[hand].items()]
        candidates += [(f"random-{k}", from_unit_cube(rng.random(SPACE_DIM))[:5]) for k in range(random_designs)]
        for source, v in candidates:
            plans.append((row, source, np.r_[v, gamma_c + v[4]]))

    specs, verdicts, indices = [], [], []
    evaluators: dict[str, TopGraspEvaluator] = {}  # one per pair
    for row, source, x in plans:
        obj = by_name.get(row["object"])
        if obj is None:
            raise ValueError(f"object {row['object']!r} of {run} is not in {objects!r}; pass objects=")
        evaluator = evaluators.get(row["pair"])
        if evaluator is None:
            evaluator = evaluators[row["pair"]] = TopGraspEvaluator(hand, obj, row["wall_angle"], quality=quality)
        verdict = evaluator.evaluate(x)
        verdicts.append(verdict)
        scores = {q: evaluator.quality_of(verdict, q) for q in QUALITY_METRICS}
        scores["plate_contacts"] = sum(s == "plate" for s in verdict.contact_sources)
        scores["finger_contacts"] = verdict.finger_contacts
        indices.append(scores)
        design = scoop_of(x)
        specs += [TrialSpec(hand, source, design, obj, seed + k, row["wall_angle"], None, object_yaw=0.0,
                            engine=engine) for k in range(trials)]
    outcomes = run_logged(specs, out / "trials.jsonl", workers=workers, progress=progress,
                          desc=f"{hand} fidelity")

    combos = []
    for i, ((row, source, x), verdict) in enumerate(zip(plans, verdicts, strict=True)):
        wins = sum(o.success for o in outcomes[i * trials:(i + 1) * trials])
        combos.append(Combination(row["pair"], row["object"], row["wall_angle"], source,
                                  {**scoop_of(x).to_dict(), "gamma_h": float(x[5])}, verdict.feasible,
                                  verdict.objective, indices[i]["gii"], wins, trials, indices[i], verdict.quality))
    summary = summarize(combos, quality)
    summary.update({"hand": hand, "run": str(run), "pairs": len(chosen), "trials_per_combination": trials,
                    "random_designs_per_pair": random_designs, "seed": seed, "engine": engine})
    atomic_write_json(out / "fidelity.json", {"summary": summary, "combinations": [
        {**c.__dict__, "success_rate": c.success_rate} for c in combos]})
    atomic_write_text(out / "fidelity.md", report(summary))
    atomic_write_bytes(out / "fidelity.png", _plot(combos, hand, quality))
    return summary


def _feasible_rho(combos: list[Combination], value) -> float | None:
    feasible = [c for c in combos if c.feasible]
    return spearman([value(c) for c in feasible], [c.success_rate for c in feasible])


def summarize(combos: list[Combination], quality: str = DEFAULT_QUALITY) -> dict:
    """Rank correlations and success by feasibility and by design source; the selection / held-out halves.

    ``quality`` names the index the combinations' objective used.
    """
    objective = [c.objective for c in combos]
    success = [c.success_rate for c in combos]
    feasible = [c for c in combos if c.feasible]
    infeasible = [c for c in combos if not c.feasible]
    within = defaultdict(list)
    for c in combos:
        within[c.pair].append(c)
    rhos = [spearman([c.objective for c in g], [c.success_rate for c in g]) for g in within.values()]
    rhos = [r for r in rhos if r is not None]
    by_source = defaultdict(list)
    for c in combos:
        by_source["random" if c.source.startswith("random-") else c.source].append(c)
    feasible_success = [c.success_rate for c in feasible]
    by_index = {k: spearman([c.indices[k] for c in feasible], feasible_success)
                for k in (feasible[0].indices if feasible else {})}
    by_index["plate_length"] = spearman([c.design["length"] for c in feasible], feasible_success)
    split = split_pairs(combos)
    halves = {side: [c for c in combos if c.pair in set(split[side])] for side in ("selection", "held_out")}
    by_half = {side: {k: _feasible_rho(group, lambda c, k=k: c.indices[k]) for k in by_index if k != "plate_length"}
               for side, group in halves.items()}
    for side, group in halves.items():
        by_half[side]["plate_length"] = _feasible_rho(group, lambda c: c.design["length"])
    return {
        "combinations": len(combos),
        "quality": quality,
        "spearman_objective_success_feasible": _feasible_rho(halves["held_out"], lambda c: c.objective),
        "spearman_objective_success_feasible_selection": _feasible_rho(halves["selection"], lambda c: c.objective),
        "spearman_objective_success_feasible_all": _feasible_rho(combos, lambda c: c.objective),
        "split": {**split, "n_feasible": {side: sum(c.feasible for c in g) for side, g in halves.items()}},
        "spearman_feasible_by_index_split": by_half,
        "spearman_feasible_by_index": by_index,
        "spearman_objective_success": spearman(objective, success),
        "spearman_gii_success_feasible": spearman([c.gii for c in feasible], [c.success_rate for c in feasible]),
        "spearman_within_pair_mean": _mean(rhos),
        "pairs_with_within_pair_rho": len(rhos),
        "success_feasible": _mean(c.success_rate for c in feasible),
        "success_infeasible": _mean(c.success_rate for c in infeasible),
        "n_feasible": len(feasible),
        "n_infeasible": len(infeasible),
        "by_source": {s: {"n": len(g), "success": float(np.mean([c.success_rate for c in g])),
                          "feasible": float(np.mean([c.feasible for c in g])),
                          "gii": float(np.mean([c.gii for c in g]))} for s, g in sorted(by_source.items())},
    }


def report(summary: dict) -> str:
    """The summary as Markdown."""
    s = summary

    def rho(v):
        return "undefined" if v is None else f"{v:+.3f}"

    def pct(v):
        return "—" if v is None else f"{v:.0%}"

    halves = s.get("spearman_feasible_by_index_split", {})

    lines = [
        f"# Fidelity of the quasi-static objective — {s.get('hand', '?')}",
        "",
        f"{s['combinations']} design–pair combinations ({s.get('pairs', '?')} pairs, "
        f"{s.get('trials_per_combination', '?')} dynamic trials each).",
        *([f"Selection half: {len(s['split']['selection'])} pairs, held-out half: {len(s['split']['held_out'])} "
           f"pairs ({s['split']['rule']})."] if "split" in s else []),
        "",
        "| measure | value |",
        "|---|---|",
        f"| Spearman ρ(objective, success), all combinations | {rho(s['spearman_objective_success'])} |",
        f"| Spearman ρ(objective, success), feasible only, held-out half (objective: {s.get('quality', 'gii')}) | "
        f"{rho(s.get('spearman_objective_success_feasible'))} |",
        f"| the same on the selection half | {rho(s.get('spearman_objective_success_feasible_selection'))} |",
        f"| Spearman ρ(GII, success), feasible only | {rho(s['spearman_gii_success_feasible'])} |",
        f"| mean within-pair Spearman ρ(objective, success) | {rho(s['spearman_within_pair_mean'])} "
        f"({s['pairs_with_within_pair_rho']} pairs) |",
        f"| success of quasi-statically feasible designs | {pct(s['success_feasible'])} (n={s['n_feasible']}) |",
        f"| success of infeasible designs | {pct(s['success_infeasible'])} (n={s['n_infeasible']}) |",
        "",
        "Among feasible designs, Spearman ρ of each quasi-static index with dynamic success (choose on the "
        "selection half, confirm on the held-out half):",
        "",
        "| index | ρ, all pairs | ρ, selection half | ρ, held-out half |",
        "|---|---|---|---|",
        *[f"| {k} | {rho(v)} | {rho(halves.get('selection', {}).get(k))} | {rho(halves.get('held_out', {}).get(k))} |"
          for k, v in s.get("spearman_feasible_by_index", {}).items()],
        "",
        "| design source | combinations | dynamic success | feasible | mean GII |",
        "|---|---|---|---|---|",
    ]
    for src, v in s["by_source"].items():
        lines.append(f"| {src} | {v['n']} | {v['success']:.0%} | {v['feasible']:.0%} | {v['gii']:.3f} |")
    return "\n".join(lines) + "\n"


def _plot(combos: list[Combination], hand: str, quality: str = DEFAULT_QUALITY) -> bytes:
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(9, 4))
    FigureCanvasAgg(fig)
    rng = np.random.default_rng(0)
    name = quality if quality != "gii" else "GII"
    for ax, key, label in ((fig.add_subplot(1, 2, 1), "quality", f"{name} (quasi-static)"),
                           (fig.add_subplot(1, 2, 2), "objective", f"objective {name} + 1/(1+Δγ)")):
        for feasible, color, name in ((True, "tab:blue", "feasible"), (False, "tab:red", "infeasible")):
            pts = [c for c in combos if c.feasible == feasible]
            if not pts:
                continue
            x = np.array([(c.gii if c.quality is None else c.quality) if key == "quality" else c.objective
                          for c in pts])
            y = np.array([c.success_rate for c in pts]) + rng.uniform(-0.02, 0.02, len(pts))
            ax.scatter(x, y, s=10, alpha=0.5, color=color, label=name)
        ax.set_xlabel(label)
        ax.set_ylabel("dynamic success rate")
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(f"{hand}: quasi-static score vs dynamic success")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def load_summary(path: str | os.PathLike) -> dict:
    """The summary of a written ``fidelity.json``."""
    return json.loads(Path(path).read_text(encoding="utf-8"))["summary"]
