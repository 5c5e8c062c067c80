"""docs/design.md's tables from the design study's run folders: ``docs/design/tables.json``.

    python scripts/design_tables.py [--runs runs/v5] [--out docs/design/tables.json]

reads the folders the study's commands wrote (``scoop-gym design``, ``cluster``, ``fidelity``, ``evaluate``; the
commands are in docs/design.md, each table's beside it in the JSON) and stores each table as Markdown with the
command that reproduces it. ``python scripts/render_docs.py`` then puts them in the page
(``<!-- rendered: table docs/design/tables.json#NAME -->``), and ``tests/test_docs_tables.py`` checks the page.
A folder that is missing leaves its tables out (the script says which).
"""

from __future__ import annotations

import json
import math
import statistics
import sys
from pathlib import Path

import catalog_report as catalogs  # the scripts beside this one
import compare_runs as compare
import numpy as np
import table_file
from table_file import TableFile

HANDS = {"ssg": ("1A,1B,1C", "OS"), "softhand": ("2A,2B,2C,2D", "none")}
SEEDS = range(6)


def runs_table(runs: Path) -> str:
    """The 300-pair design runs of both hands and both indices."""
    from scoop_gym.agents.design.runner import DESIGNS_FILE, read_designs

    lines = ["| hand, quality | pairs | feasible | mean generations | median evaluations | median objective | "
             "median GII | median Δγ (90th pct.) | s per pair, median (max) | median l, δx mm |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for hand in HANDS:
        for quality, suffix in (("gii", "gii"), ("force_margin", "fm"), ("ferrari_canny", "fc")):
            path = runs / f"{hand}-{suffix}" / DESIGNS_FILE
            if not path.is_file():
                continue
            rows = read_designs(path)
            ok = [r for r in rows if r["feasible"]]
            dgamma = [math.degrees(r["alignment"]) for r in ok]
            seconds = [r["seconds"] for r in rows]
            lines.append(
                f"| {hand}, {quality} | {len(rows)} | {len(ok)} | "
                f"{statistics.mean(r['generations'] for r in rows):.1f} | "
                f"{statistics.median(r['evaluations'] for r in rows):.0f} | "
                f"{statistics.median(r['objective'] for r in rows):.3f} | "
                f"{statistics.median(r['gii'] for r in ok):.3f} | "
                f"{statistics.median(dgamma):.2f}° ({np.percentile(dgamma, 90):.1f}°) | "
                f"{statistics.median(seconds):.2f} ({max(seconds):.2f}) | "
                f"{1e3 * statistics.median(r['length'] for r in rows):.0f}, "
                f"{1e3 * statistics.median(r['dx'] for r in rows):.0f} |")
    return "\n".join(lines) + "\n"


def bic_table(runs: Path) -> str:
    """BIC per K at EM seed 0 and K by BIC at seeds 0–5, for each hand's GII run."""
    lines = ["| hand | BIC per K = 1…8 at seed 0 (full covariance) | K by BIC at seeds 0–5 | the source's K |",
             "|---|---|---|---|"]
    source = {"ssg": 3, "softhand": 4}
    for hand in HANDS:
        catalogs = [runs / f"{hand}-gii" / "catalog" / "catalog.json"] + \
                   [runs / "clu" / f"{hand}-{s}" / "catalog.json" for s in SEEDS if s > 0]
        if not all(c.is_file() for c in catalogs):
            continue
        metas = [json.loads(c.read_text(encoding="utf-8"))["meta"] for c in catalogs]
        first = metas[0]
        best = first["ks"][first["bic"].index(min(first["bic"]))]
        bic = ", ".join(f"**{b:.0f}**" if k == best else f"{b:.0f}" for k, b in zip(first["ks"], first["bic"],
                                                                                      strict=True))
        lines.append(f"| {hand} | {bic} | {', '.join(str(m['k']) for m in metas)} | {source[hand]} |")
    return "\n".join(lines) + "\n"


def clusters_table(runs: Path) -> str:
    """The scoops of each hand's clustered runs (GII and force margin, all pairs)."""
    lines = ["| hand | scoop | weight | designs | δx mm | δy mm | l mm | w mm | γs ° |",
             "|---|---|---|---|---|---|---|---|---|"]
    for hand in HANDS:
        for suffix in ("gii", "fm"):
            path = runs / f"{hand}-{suffix}" / "catalog" / "catalog.json"
            if not path.is_file():
                continue
            catalog = json.loads(path.read_text(encoding="utf-8"))
            meta = catalog["meta"]
            for s in catalog["scoops"]:
                name = s["name"]
                lines.append(f"| {hand} | {name} | {meta['weights'][name]:.2f} | {meta['sizes'][name]} | "
                             f"{1e3 * s['dx']:.1f} | {1e3 * s['dy']:.1f} | {1e3 * s['length']:.1f} | "
                             f"{1e3 * s['width']:.1f} | {math.degrees(s['gamma_s']):.1f} |")
    return "\n".join(lines) + "\n"


def fidelity_table(folder: Path) -> str:
    """``scoop-gym fidelity``'s own report (``fidelity.md``) without its heading."""
    text = (folder / "fidelity" / "fidelity.md").read_text(encoding="utf-8")
    return text[text.index("| measure |"):].strip() + "\n"


RUN_LABELS = {"gii": "GII designs", "fm": "force-margin designs", "fc": "Ferrari–Canny designs"}
"""The design runs of a hand (``runs/HAND-SUFFIX``) whose fidelity studies are compared pair by pair."""


def paired_table(runs: Path, hand: str, reps: int = 20000) -> str:
    """Dynamic success of each design run's designs (GII, and the other indices' runs that exist) and of the best
    catalog scoop on these pairs, on the same fidelity pairs and trials: each difference's mean over pairs with a
    95 % percentile bootstrap over pairs."""
    def of(suffix: str) -> dict[str, dict[str, float]]:
        combos = json.loads((runs / f"{hand}-{suffix}" / "fidelity" / "fidelity.json").read_text(encoding="utf-8"))
        out: dict[str, dict[str, float]] = {}
        for c in combos["combinations"]:
            out.setdefault(c["source"], {})[c["pair"]] = c["success_rate"]
        return out

    studies = {suffix: of(suffix) for suffix in RUN_LABELS
               if suffix == "gii" or (runs / f"{hand}-{suffix}" / "fidelity" / "fidelity.json").is_file()}
    gii = studies["gii"]
    pairs = sorted(gii["designed"])
    catalog = [name for name in gii if name != "designed" and not name.startswith("random")]
    reference = max(catalog, key=lambda name: (np.mean([gii[name][p] for p in pairs]), name))
    series = {RUN_LABELS[k]: [v["designed"][p] for p in pairs] for k, v in studies.items()}
    series[reference] = [gii[reference][p] for p in pairs]
    others = [RUN_LABELS[k] for k in studies if k != "gii"]
    compared = [("GII designs", o) for o in others] + [(a, reference) for a in ["GII designs", *others]]
    rng = np.random.default_rng(0)
    draws = rng.integers(0, len(pairs), size=(reps, len(pairs)))
    lines = [f"| {hand}, {len(pairs)} fidelity pairs | mean dynamic success | difference, mean over pairs [95 % CI] |",
             "|---|---|---|"]
    for a, b in compared:
        d = np.asarray(series[a]) - np.asarray(series[b])
        lo, hi = np.percentile(d[draws].mean(axis=1), [2.5, 97.5])
        points = [int(round(100 * v)) for v in (d.mean(), lo, hi)]  # whole points, no "-0"
        lines.append(f"| {a} − {b} | {np.mean(series[a]):.0%} − {np.mean(series[b]):.0%} | "
                     f"{points[0]:+d} [{points[1]:+d}, {points[2]:+d}] points |")
    return "\n".join(lines) + "\n"


def bench_table(path: Path) -> str:
    """``scoop-gym bench --what design``'s figures against SPEC §6's targets, one column per hand."""
    design = json.loads(path.read_text(encoding="utf-8"))["design"]
    by = {key: {r["hand"]: r for r in design[key]} for key in ("evaluator", "ga")}
    by["pool"] = {r["hand"]: r for r in design["pool"] if r.get("method", "ga") == "ga"}
    others = {r["hand"]: r for r in design["pool"] if r.get("method", "ga") != "ga"}  # a hand's default, not the GA
    hands = list(by["ga"])

    def row(label: str, cell, target: str) -> str:
        return f"| {label} | " + " | ".join(cell(h) for h in hands) + f" | {target} |"

    lines = ["| measure | " + " | ".join(hands) + " | target |", "|---|" + "---|" * len(hands) + "---|",
             row("quasi-static evaluation, median (max) over 20 pairs, aligned random designs",
                 lambda h: f"{by['evaluator'][h]['ms_per_evaluation_median']:.2f} ms "
                           f"({by['evaluator'][h]['ms_per_evaluation_max']:.2f})", "≤ 2 ms"),
             row("GA per pair, one core, median (max) over 20 pairs",
                 lambda h: f"**{by['ga'][h]['seconds_per_pair_median']:.2f} s** "
                           f"({by['ga'][h]['seconds_per_pair_max']:.2f})", "≤ 2 s"),
             row("speed-up over the source's 170 s per optimization",
                 lambda h: f"{170.0 / by['ga'][h]['seconds_per_pair_median']:.0f}×", "≥ 85×"),
             row("generations per pair (mean) / evaluations (median)",
                 lambda h: f"{by['ga'][h]['generations_mean']:.1f} / {by['ga'][h]['evaluations_median']:.0f}", "—"),
             row("24 pairs on 2 workers vs 1 (pool start-up included)",
                 lambda h: f"{by['pool'][h]['speedup']:.2f}×", "≥ 1.8×"),
             row("300 pairs on 2 workers, projected from the pool",
                 lambda h: f"{by['pool'][h]['projected_300_pairs_minutes']:.1f} min", "≤ 10 min")]
    for method in dict.fromkeys(r["method"] for r in others.values()):
        mine = {h: r for h, r in others.items() if r["method"] == method}  # "—" for a hand with another default
        n = next(iter(mine.values()))["pairs"]
        lines += [row(f"{method} (the default) per pair, median over {n} pairs on 2 workers",
                      lambda h, mine=mine: f"{mine[h]['seconds_per_pair_median']:.2f} s" if h in mine else "—", "—"),
                  row(f"300 pairs on 2 workers with {method}, projected from the pool",
                      lambda h, mine=mine: f"**{mine[h]['projected_300_pairs_minutes']:.1f} min**"
                      if h in mine else "—", "≤ 10 min")]
    return "\n".join(lines) + "\n"


def build(runs: Path) -> TableFile:
    """Every table whose run folders exist: ``{name: {"command": ..., "markdown": ...}}``."""
    out = TableFile()
    add = out.add

    add("runs", f"scoop-gym design --hand HAND --method ga --objects design --orientations 6 --seed 0 "
        f"[--quality force_margin] --workers 2 --out {runs}/HAND-gii|fm", lambda: runs_table(runs))
    add("bic", f"scoop-gym cluster {runs}/HAND-gii --prefix gii- [--seed S --out {runs}/clu/HAND-S]",
        lambda: bic_table(runs))
    add("clusters", f"scoop-gym cluster {runs}/HAND-gii --prefix gii-; scoop-gym cluster {runs}/HAND-fm --prefix fm-",
        lambda: clusters_table(runs))
    for hand, (table, original) in HANDS.items():
        g = f"{runs}/{hand}-gii"
        add(f"optimizers-{hand}", f"python scripts/compare_runs.py {g} {g}-random {g}-cmaes",
            lambda g=g: compare.table([g, f"{g}-random", f"{g}-cmaes"]))
        for suffix in RUN_LABELS:
            folder = runs / f"{hand}-{suffix}"
            if suffix != "gii" and not folder.is_dir():
                continue  # that index was not run for this hand
            add(f"fidelity-{hand}-{suffix}", f"scoop-gym fidelity {folder} --pairs 50 --random 2 --trials 5 "
                "--workers 2", lambda folder=folder: fidelity_table(folder))
        add(f"paired-{hand}", f"scoop-gym fidelity {runs}/{hand}-gii|fm|fc ... (the studies' fidelity.json)",
            lambda hand=hand: paired_table(runs, hand))
        results = f"{runs}/{hand}-heldout/results.json"
        add(f"heldout-{hand}", f"python scripts/catalog_report.py {results} gii- fm- {table} {original}",
            lambda results=results, table=table, original=original:
            catalogs.table(results, ["gii-", "fm-", table, original]))
    for hand, tilted in (("ssg", ["1A", "1B", "1C"]), ("softhand", ["2B", "2C", "2D"])):
        results = f"{runs}/gamma/{hand}/results.json"
        groups = tilted + [f"{name}-" for name in tilted]  # "1A-": the scoop of that name with γs negated
        add(f"gamma-{hand}", f"python scripts/catalog_report.py {results} {' '.join(groups)}",
            lambda results=results, groups=groups: catalogs.table(results, groups))
    g = f"{runs}/ssg-gii"
    add("stall-ssg", f"python scripts/compare_runs.py {g} {runs}/ssg-stall5",
        lambda: compare.table([g, f"{runs}/ssg-stall5"]))
    add("bench-design", f"scoop-gym bench --what design --out {runs}/bench-design-full.json",
        lambda: bench_table(runs / "bench-design-full.json"))
    small = f"{runs}/ssg-small/results.json"
    add("small-ssg", f"python scripts/catalog_report.py {small} gii- fm- 1A,1B,1C OS",
        lambda: catalogs.table(small, ["gii-", "fm-", "1A,1B,1C", "OS"]))
    return out


def main(argv=None) -> int:
    return table_file.main(build, __doc__.splitlines()[0], "docs/design/tables.json", argv)


if __name__ == "__main__":
    sys.exit(main())
