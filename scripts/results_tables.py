"""docs/results.md's and docs/engines.md's measured tables from their commands' output files: docs/results/tables.json.

    python scripts/results_tables.py [--runs runs/v5] [--out docs/results/tables.json]

reads ``solver-study.json`` (``python scripts/solver_sensitivity.py --workers 2 --out RUNS/solver-study.json``),
``physics-cost.json`` (``python scripts/physics_cost.py --trials 10 --out RUNS/physics-cost.json``),
``memory.json`` (``scoop-gym validate --what memory --out RUNS/memory.json``), ``bench-full.json``
(``scoop-gym bench --what trials,rl --engine both --out RUNS/bench-full.json``) and ``trial-profile.json``
(``python scripts/trial_profile.py --out RUNS/trial-profile.json``) and stores each table as Markdown
with its command. ``python scripts/render_docs.py`` puts them in the pages; a missing file leaves its tables out.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import table_file  # beside this script
from table_file import TableFile

HALF = 70
"""The solver study's trials per hand: the SSG's come first (``validation.AGREEMENT_CONDITIONS``)."""


def _agreement(a: list[bool], b: list[bool]) -> float:
    return sum(x == y for x, y in zip(a, b, strict=True)) / len(a)


def solver_table(path: Path) -> str:
    """Each compared pair of settings: trial-by-trial agreement overall and per hand, with the success counts."""
    study = json.loads(path.read_text(encoding="utf-8"))
    success = study["success"]
    lines = ["| compared | agreement (successes) | SSG half (70) | SoftHand half (70) |", "|---|---|---|---|"]
    for pair in study["pairs"]:
        a, b = pair["a"], pair["b"]
        x, y = success[a], success[b]
        lines.append(f"| {a} vs {b} | {_agreement(x, y):.1%} ({sum(x)} vs {sum(y)}) | "
                     f"{_agreement(x[:HALF], y[:HALF]):.1%} | {_agreement(x[HALF:], y[HALF:]):.1%} |")
    return "\n".join(lines) + "\n"


def memory_table(path: Path) -> str:
    m = json.loads(path.read_text(encoding="utf-8"))["memory"]
    return ("| resets | hand | RSS at start | RSS at end | growth |\n|---|---|---|---|---|\n"
            f"| {m['resets']} | {m['hand']} | {m['rss_start_mb']:.1f} MiB | {m['rss_end_mb']:.1f} MiB | "
            f"{m['growth_percent']:+.2f} % |\n")


def trials_table(bench: dict) -> str:
    """Scripted trials per second per core: the bench object and the training objects, with the MuJoCo ratios."""
    training = {(r["engine"], r["hand"]): r for r in bench.get("training_trials", [])}
    ratios = {r["hand"]: r for r in bench.get("engine_ratios", [])}
    lines = ["| hand | engine | cracker box: trials/s/core (ms per trial) | training objects: trials/s/core (ms per "
             "trial) | a trial over its raw physics, reset included | MuJoCo / PyBullet (cracker box, training) |",
             "|---|---|---|---|---|---|"]
    for r in bench["trials"]:
        t = training.get((r["engine"], r["hand"]))
        ratio = ratios.get(r["hand"]) if r["engine"] == "mujoco" else None
        lines.append(f"| {r['hand']} | {r['engine']} | {r['trials_per_s_per_core']:.1f} ({r['ms_per_trial']:.0f}) | "
                     + (f"{t['trials_per_s_per_core']:.1f} ({t['ms_per_trial']:.0f}) | {t['physics_ratio']:.2f}× |"
                        if t else "– | – |")
                     + (f" {ratio['trials_per_s_ratio']:.2f}×, {ratio['training_trials_per_s_ratio']:.2f}× |"
                        if ratio and "training_trials_per_s_ratio" in ratio else " – |"))
    return "\n".join(lines) + "\n"


def overhead_table(bench: dict) -> str:
    """``env.step`` against raw stepping: the hand holding still, and one scripted grasp replayed."""
    lines = ["| hand | engine | hand still: env / raw µs per physics step (ratio) | one grasp: env / raw µs per "
             "physics step (ratio) |", "|---|---|---|---|"]
    grasp = {(r["engine"], r["hand"]): r for r in bench["grasp_overhead"]}
    for r in bench["env_overhead"]:
        g = grasp[(r["engine"], r["hand"])]
        lines.append(f"| {r['hand']} | {r['engine']} | {r['env_us_per_physics_step']:.1f} / "
                     f"{r['raw_us_per_physics_step']:.1f} ({r['overhead_ratio']:.2f}×) | "
                     f"{g['env_us_per_physics_step']:.1f} / {g['raw_us_per_physics_step']:.1f} "
                     f"({g['overhead_ratio']:.2f}×) |")
    return "\n".join(lines) + "\n"


def pool_table(bench: dict) -> str:
    lines = ["| engine | trials (SSG) | 1 worker | 2 workers | speed-up |", "|---|---|---|---|---|"]
    for p in bench["pool"] or []:
        lines.append(f"| {p['engine']} | {p['trials']} | {p['serial_seconds']:.2f} s | {p['pool_seconds']:.2f} s | "
                     f"{p['speedup']:.2f}× |")
    m = bench.get("machine_scaling")
    if m:
        lines.append(f"| (a CPU-bound loop, the machine's own) | – | {m['serial_seconds']:.2f} s | "
                     f"{m['pool_seconds']:.2f} s | {m['speedup']:.2f}× |")
    return "\n".join(lines) + "\n"


def rl_table(bench: dict) -> str:
    rl = bench["rl"]
    lines = ["| hand | PPO row | engine | env steps/s per core (median of repeats) |", "|---|---|---|---|"]
    for r in rl["ppo"]:
        lines.append(f"| {r['hand']} | {r['variant']} | {r['engine']} | {r['env_steps_per_s_per_core']:.0f} |")
    for r in rl.get("ratios", []):
        lines.append(f"| {r['hand']} | {r['variant']} | MuJoCo / PyBullet | {r['mujoco_over_pybullet']:.2f}× |")
    return "\n".join(lines) + "\n"


def targets_list(bench: dict) -> str:
    """Issue 24's throughput targets against the run's figures, one line each, met or not."""
    def verdict(ok: bool) -> str:
        return "met" if ok else "**not met**"

    ppo = {(r["hand"], r["variant"], r["engine"]): r["env_steps_per_s_per_core"]
           for r in (bench.get("rl") or {}).get("ppo", [])}
    ratios = {r["hand"]: r["training_trials_per_s_ratio"] for r in bench.get("engine_ratios", [])
              if "training_trials_per_s_ratio" in r}
    physics = {r["hand"]: r["physics_ratio"] for r in bench.get("training_trials", []) if r["engine"] == "mujoco"}
    names = {"ssg": "SSG", "softhand": "SoftHand"}

    def both(values: dict, digits: int = 2) -> str:
        return ", ".join(f"{names.get(h, h)} {v:.{digits}f}×" for h, v in values.items())

    lines = []  # a bench run without a measure leaves its line out
    if ("ssg", "residual", "mujoco") in ppo:
        rate = ppo[("ssg", "residual", "mujoco")]
        lines.append(f"- PPO (residual) trains at {rate:,.0f} env steps/s per core on the SSG with MuJoCo (target "
                     f"≥ 1,000): {verdict(rate >= 1000)}.")
    if ratios:
        lines.append(f"- MuJoCo runs PyBullet's scripted-trial rate on the training objects times {both(ratios)} "
                     f"(target ≥ 3× on both hands): {verdict(all(v >= 3.0 for v in ratios.values()))}.")
    if physics:
        lines.append(f"- A MuJoCo trial on the training objects costs its raw `mj_step` time times "
                     f"{both(physics, 3)}, reset included (target ≤ 1.33×): "
                     f"{verdict(all(v <= 1.33 for v in physics.values()))}.")
    return "\n".join(lines) + "\n"


def profile_table(path: Path) -> str:
    """Where a MuJoCo trial's time beyond its physics goes: each wrapped block's seconds (they nest)."""
    profile = json.loads(path.read_text(encoding="utf-8"))
    lines = [f"| block ({profile['trials']} {profile['hand']} trials with {profile['scoop']}, training objects, "
             f"{profile['total_seconds']:.2f} s in all) | seconds | share of the total |", "|---|---|---|"]
    for label, seconds in sorted(profile["blocks"].items(), key=lambda kv: -kv[1]):
        lines.append(f"| {label} | {seconds:.3f} | {seconds / profile['total_seconds']:.0%} |")
    return "\n".join(lines) + "\n"


def physics_cost_table(path: Path) -> str:
    rows = json.loads(path.read_text(encoding="utf-8"))["rows"]
    lines = ["| variant (scripted trials, cracker box) | µs per physics step | physics share of env.step | "
             "ms per env.step |", "|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['variant']} | {r['us_per_physics_step']:.0f} | {100 * r['physics_share']:.0f} % | "
                     f"{r['ms_per_env_step']:.2f} |")
    return "\n".join(lines) + "\n"


def vecbench_table(path: Path) -> str:
    """``python -m scoop_gym.agents.rl.vecbench``'s env steps per second per setting, with the load it ran under."""
    from scoop_gym.agents.rl.vecbench import table

    doc = json.loads(path.read_text(encoding="utf-8"))
    load = doc.get("load_average")
    where = f"ScoopGrasp-v0 on {doc.get('engine', 'pybullet')}; load average {load[0]:.1f} at the end of the run" \
        if load else f"ScoopGrasp-v0 on {doc.get('engine', 'pybullet')}"
    return table(doc["results"]) + f"\n\nEnv steps per second summed over the envs, median of the repeats ({where}).\n"


def build(runs: Path) -> TableFile:
    out = TableFile()
    add = out.add

    add("solver", f"python scripts/solver_sensitivity.py --workers 2 --out {runs}/solver-study.json",
        lambda: solver_table(runs / "solver-study.json"))
    add("memory", f"scoop-gym validate --what memory --out {runs}/memory.json",
        lambda: memory_table(runs / "memory.json"))
    add("physics-cost", f"python scripts/physics_cost.py --trials 10 --out {runs}/physics-cost.json",
        lambda: physics_cost_table(runs / "physics-cost.json"))
    command = f"scoop-gym bench --what trials,rl --engine both --out {runs}/bench-full.json"

    def bench() -> dict:
        return json.loads((runs / "bench-full.json").read_text(encoding="utf-8"))

    add("bench-trials", command, lambda: trials_table(bench()))
    add("bench-overhead", command, lambda: overhead_table(bench()))
    add("bench-pool", command, lambda: pool_table(bench()))
    add("bench-rl", command, lambda: rl_table(bench()))
    add("bench-targets", command, lambda: targets_list(bench()))
    add("trial-profile", f"python scripts/trial_profile.py --out {runs}/trial-profile.json",
        lambda: profile_table(runs / "trial-profile.json"))
    add("vecbench", "python -m scoop_gym.agents.rl.vecbench --engine mujoco --repeats 3 --dataset "
        f"runs/leaderboard/data/select-dataset-ssg-mujoco-0ab929789a035774 --out {runs}/vecbench.json",
        lambda: vecbench_table(runs / "vecbench.json"))
    return out


def main(argv=None) -> int:
    return table_file.main(build, __doc__.splitlines()[0], "docs/results/tables.json", argv)


if __name__ == "__main__":
    sys.exit(main())
