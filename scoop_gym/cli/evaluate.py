"""``scoop-gym evaluate``: scripted scoop grasp trials per (scoop, object), success rates to JSON."""

from __future__ import annotations

import argparse
from pathlib import Path

from scoop_gym.cli.common import (
    add_backend_args,
    add_engine_arg,
    add_solver_args,
    check_gap,
    check_positive,
    solver_from_args,
)
from scoop_gym.runlock import exclusive_run


def add_commands(sub) -> None:
    p = sub.add_parser("evaluate", help="run scripted scoop grasp trials and write success rates",
                       description="Run TRIALS scripted scoop grasps per (scoop, object[, wall angle]) and "
                                   "write one JSON row per (scoop, object). Finished trials are logged to "
                                   "OUT's .trials.jsonl as they end; the same command resumes after a kill.")
    p.add_argument("--hand", required=True, help="ssg or softhand")
    p.add_argument("--scoops", default=None,
                   help="comma list of catalog names, 'original', 'none' and catalog JSON paths "
                        "(default: the hand's whole catalog plus none)")
    p.add_argument("--objects", default="training",
                   help="built-in set name, object names as a comma list, or a YAML path (default: training)")
    p.add_argument("--trials", type=int, default=10, help="trials per condition (default: 10)")
    p.add_argument("--seed", type=int, default=0, help="base seed; trial k uses seed + k (default: 0)")
    p.add_argument("--wall-angles", default=None, metavar="K|A,B,...",
                   help="an integer K: K evenly spaced wall angles in [0, 2pi); else a comma list in rad "
                        "(write 4.0 for one angle of 4 rad); each angle gets TRIALS trials (default: one "
                        "angle drawn per trial)")
    p.add_argument("--gap", type=float, default=None, help="object-to-wall distance, m (default: randomized)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    add_backend_args(p)
    p.add_argument("--no-randomize", action="store_true", help="nominal pose, friction and mass")
    add_solver_args(p, "the trials")
    add_engine_arg(p, "the trials")
    p.add_argument("--out", default=None,
                   help="results JSON (default: runs/evaluate-HAND-seedS/results.json, "
                        "runs/evaluate-HAND-mujoco-seedS/results.json with --engine mujoco)")
    p.set_defaults(func=cmd_evaluate)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from scoop_gym.atomic import atomic_write_json
    from scoop_gym.cli.common import parse_wall_angles
    from scoop_gym.design import CATALOGS, NO_SCOOP_NAME, check_hand
    from scoop_gym.sim.settings import SolverSettings
    from scoop_gym.stats import format_table, summarize
    from scoop_gym.trials import run_trials

    hand = check_hand(args.hand)
    check_positive("--trials", args.trials)
    check_positive("--workers", args.workers)
    gap = check_gap(args.gap)
    angles = parse_wall_angles(args.wall_angles)
    scoops = args.scoops if args.scoops is not None else ",".join([*CATALOGS[hand], NO_SCOOP_NAME])
    engine = "" if args.engine == "pybullet" else f"-{args.engine}"
    out = Path(args.out) if args.out else Path("runs") / f"evaluate-{hand}{engine}-seed{args.seed}" / "results.json"
    # Each finished trial goes to a log beside the results: re-running the command resumes.
    log = out.with_name(out.stem + ".trials.jsonl")
    solver = solver_from_args(args)
    if solver == SolverSettings():
        solver = None  # the env's own settings: the same trial keys as every run that passes no solver
    out.parent.mkdir(parents=True, exist_ok=True)
    # One writer per output: a second evaluate on the same --out would log every trial twice (results.json.lock).
    with exclusive_run(out, folder=False):
        outcomes = run_trials(hand, scoops, args.objects, trials=args.trials, seed=args.seed, wall_angles=angles,
                              gap=gap, workers=args.workers, progress=True, randomize=not args.no_randomize,
                              log=log, backend=args.backend, address=args.address, solver=solver,
                              engine=args.engine)
        rows = summarize(outcomes)
        atomic_write_json(out, rows)
    print(format_table(rows))
    physics = ("" if solver is None else f" at {solver.label}") + ("" if args.engine == "pybullet" else
                                                                  f" on {args.engine}")
    print(f"\n{len(outcomes)} trials{physics} -> {out} (trial log: {log})")
    return 0
