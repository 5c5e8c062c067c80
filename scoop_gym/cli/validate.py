"""``scoop-gym validate``: simulator checks, outcome agreement with a finer physics step, memory over resets and
determinism against the recorded fingerprints (:mod:`scoop_gym.validation`)."""

from __future__ import annotations

import argparse

from scoop_gym.cli.common import add_engine_arg, add_solver_args, check_positive, solver_from_args
from scoop_gym.runlock import exclusive_run


def add_commands(sub) -> None:
    p = sub.add_parser("validate", help="check the simulator: solver and engine agreement, memory over resets",
                       description="Outcome agreement with a 4x finer physics step over a varied trial list, "
                                   "PyBullet against MuJoCo, and resident memory over many resets "
                                   "(docs/results.md, docs/engines.md).")
    p.add_argument("--what", default="solver,memory",
                   help="comma list of: solver, memory, determinism (replays docs/fingerprints/rollouts.json: "
                        "bit for bit where it was recorded, within a tolerance elsewhere), engines (the "
                        "training set x every catalog scoop and none x 4 wall angles x --trials seeds on both "
                        "engines: agreement per cell, a table and a plot), sensitivity (every stated parameter of "
                        "docs/modelling.md at its low, default and high settings: the headline conclusions with "
                        "their intervals, labels, tornado plots and a page; resumes; needs --out)")
    p.add_argument("--quick", action="store_true",
                   help="with --what sensitivity: tiny budgets (a few minutes on 2 cores), for the tests")
    p.add_argument("--fingerprints", default=None,
                   help="with --what determinism: recorded fingerprints (default: the checkout's)")
    p.add_argument("--trials", type=int, default=1, help="seeds per condition in the solver study")
    p.add_argument("--engine-trials", type=int, default=5,
                   help="with --what engines: seeds per (object, scoop, wall angle) on each engine (default: 5)")
    p.add_argument("--wall-angles", type=int, default=4,
                   help="with --what engines: wall angles per cell, evenly spaced from 0 (default: 4)")
    add_solver_args(p, "the settings under test")
    add_engine_arg(p, "the solver study and the sensitivity study (default there: mujoco)", default=None)
    p.add_argument("--hands", default="ssg,softhand", help="with --what engines: comma list of hands")
    p.add_argument("--objects", default="training",
                   help="with --what engines: set name, object names or YAML (default: training)")
    p.add_argument("--resets", type=int, default=2000, help="resets in the memory study")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--out", default=None, help="also write the figures to this JSON file")
    p.set_defaults(func=cmd_validate)


def cmd_validate(args: argparse.Namespace) -> int:
    from scoop_gym import validation
    from scoop_gym.atomic import atomic_write_json

    what = {w.strip() for w in args.what.split(",") if w.strip()}
    unknown = what - {"solver", "memory", "determinism", "engines", "sensitivity"}
    if unknown:
        raise ValueError(f"--what takes solver, memory, determinism, engines and/or sensitivity, got {sorted(unknown)}")
    if "sensitivity" in what and not args.out:
        raise ValueError("--what sensitivity needs --out FILE.json (its resumable log and plots go beside it)")
    engine = args.engine or "pybullet"
    check_positive("--trials", args.trials)
    check_positive("--engine-trials", args.engine_trials)
    check_positive("--wall-angles", args.wall_angles)
    result: dict = {}
    if "solver" in what:
        settings = solver_from_args(args)
        r = validation.solver_agreement(settings, trials=args.trials, workers=args.workers, progress=True,
                                        engine=engine)
        result["solver"] = r
        print(f"solver ({engine}, {settings.label_on(engine)}): {r['trials']} trials, agreement "
              f"{100 * r['agreement']:.1f}% with the 4x finer step ({r['successes']} vs {r['reference_successes']} "
              f"successes; {r['seconds']:.0f} s vs {r['reference_seconds']:.0f} s)")
    if "memory" in what:
        r = validation.reset_memory(resets=args.resets)
        result["memory"] = r
        print(f"memory: {r['resets']} resets, RSS {r['rss_start_mb']:.1f} -> {r['rss_end_mb']:.1f} MiB "
              f"({r['growth_percent']:+.2f}%)")
    if "determinism" in what:
        r = validation.determinism_check(args.fingerprints or validation.RECORDED_FINGERPRINTS)
        drift = r.pop("drift")
        result["determinism"] = {**r, "summary": drift.summary(), "identical": drift.identical,
                                 "episodes": drift.episodes}
        where = "where they were recorded: bit for bit" if r["same_machine"] else (
            f"recorded on {r['recorded_on']}, this is {r['here']}: within the tolerance for another machine")
        print(f"determinism ({where}): {'passed' if r['passed'] else 'FAILED'}; {drift.summary()}")
        if r["lock_drift"]:
            print("  not the locked dependency set: " + ", ".join(
                f"{n} {lk or '-'} -> {got or '-'}" for n, (lk, got) in r["lock_drift"].items()))
    if "engines" in what:
        from pathlib import Path

        from scoop_gym.hands import get_hand

        hands = [get_hand(h).name for h in args.hands.split(",") if h.strip()]
        folder = Path(args.out).parent if args.out else Path("runs") / "engines"
        with exclusive_run(folder / "trials"):  # one writer per folder of resumable trial logs
            r = validation.engine_agreement(hands, objects=args.objects, trials=args.engine_trials,
                                            wall_angles=args.wall_angles, workers=args.workers, progress=True,
                                            log_dir=folder / "trials")
        result["engines"] = r
        table = validation.engine_table(r)
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "engines.md").write_text(table, encoding="utf-8")
        (folder / "engines.png").write_bytes(validation.engine_plot(r))
        print(table)
        print(f"engines: {100 * r['agreement']:.1f} % of cells within {100 * r['tolerance']:.0f} points, "
              f"{100 * r['trial_agreement']:.1f} % of trials alike; PyBullet {r['seconds']['pybullet']:.0f} s, "
              f"MuJoCo {r['seconds']['mujoco']:.0f} s -> {folder / 'engines.md'}, {folder / 'engines.png'}")
        if args.wall_angles > 1:
            print("the same outcome at every wall angle: " + ", ".join(
                f"{e} {100 * v:.1f} % of seeds" for e, v in r["angle_consistency"].items()))
    if "sensitivity" in what:
        from pathlib import Path

        from scoop_gym.agents.sensitivity import run_study
        from scoop_gym.trials import default_workers

        out = Path(args.out)
        # Alone, the study writes --out itself; with other checks, a file of its own beside it.
        study = out if what == {"sensitivity"} else out.with_name(out.stem + "-sensitivity.json")
        with exclusive_run(study, folder=False):
            r = run_study(study, quick=args.quick, engine=args.engine or "mujoco",
                          workers=args.workers or default_workers(), progress=True)
        for name, lab in r["labels"].items():
            on = f" on {', '.join(lab['on'])}" if lab["on"] else ""
            print(f"{name}: {lab['label']}{on} (default {lab['default']})")
        print(f"sensitivity: {len(r['rows'])} rows in {r['seconds']:.0f} s -> {study}, {study.with_suffix('.md')}")
        if what == {"sensitivity"}:
            return 0
    if args.out:
        atomic_write_json(args.out, result)
        print(f"-> {args.out}")
    return 0 if result.get("determinism", {}).get("passed", True) else 1
