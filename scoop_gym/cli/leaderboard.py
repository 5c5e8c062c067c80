"""``scoop-gym leaderboard``: the learning benchmark of the shipped manifest, resumably, into a run folder
(:mod:`scoop_gym.agents.leaderboard`)."""

from __future__ import annotations

import argparse
from pathlib import Path

from scoop_gym.cli.common import check_positive


def add_commands(sub) -> None:
    p = sub.add_parser("leaderboard", help="run the learning benchmark (tracks control, select, design) into a "
                                           "folder, resumably: results.json, curves, leaderboard.md",
                       description="Run every row of the shipped manifest (scoop_gym/agents/leaderboard/"
                                   "manifest.yml: reference policies and stable-baselines3 agents, per hand, engine "
                                   "and seed) that OUT/runs.jsonl does not hold yet, then write OUT/results.json "
                                   "(per-seed scores, IQM, mean, stratified-bootstrap intervals, probability of "
                                   "improvement over the track's reference, provenance), learning curves "
                                   "(OUT/curves/) and OUT/leaderboard.md. A killed run resumes where it stopped.")
    p.add_argument("--quick", action="store_true",
                   help="tiny budgets (a few hundred env steps, 2 seeds, 3 episodes, MuJoCo only): a smoke run")
    p.add_argument("--track", default=None, metavar="T[,T]",
                   help="tracks to run: control, select, design (default: all)")
    p.add_argument("--hand", default=None, metavar="H[,H]", help="hands: ssg, softhand (default: both)")
    p.add_argument("--engine", default=None, metavar="E[,E]",
                   help="engines: the first trains and evaluates every row, the others get the references and "
                        "each track's best learned row (default: mujoco,pybullet; --quick: mujoco)")
    p.add_argument("--workers", type=int, default=1, help="units run at once (default: 1)")
    p.add_argument("--manifest", default=None, help="another manifest file (same schema)")
    p.add_argument("--out", required=True, help="the run folder (created; re-run the same command to resume)")
    p.add_argument("--status", action="store_true",
                   help="run nothing: show what OUT holds of the plan (with the same --quick, --track, --hand, "
                        "--engine, --manifest), the worker time spent and an estimate of what is left")
    p.add_argument("--partial", default=None, metavar="DEST",
                   help="run nothing: write DEST/results.json, DEST/curves/ and DEST/leaderboard.md from the rows "
                        "OUT has finished so far (every seed done), marked as a partial board with the rows still "
                        "to run (OUT may be being written by a run)")
    p.set_defaults(func=cmd_leaderboard)


def cmd_leaderboard(args: argparse.Namespace) -> int:
    from scoop_gym.agents.leaderboard.run import BOARD_FILE, RESULTS_FILE, run_leaderboard

    check_positive("--workers", args.workers)
    if args.status:
        from scoop_gym.agents.leaderboard.status import format_status, run_status

        rows = run_status(args.out, quick=args.quick, tracks=args.track, hands=args.hand, engines=args.engine,
                          manifest=args.manifest)
        print(format_status(rows, workers=max(args.workers, 2)))
        return 0
    if args.partial is not None:
        from scoop_gym.agents.leaderboard.partial import partial_results
        from scoop_gym.agents.leaderboard.run import write_outputs

        if Path(args.partial).resolve() == Path(args.out).resolve():
            raise ValueError("--partial DEST must be another folder than --out: the run writes its own results there")
        results = partial_results(args.out, quick=args.quick, tracks=args.track, hands=args.hand,
                                  engines=args.engine, manifest=args.manifest)
        dest = Path(args.partial)
        dest.mkdir(parents=True, exist_ok=True)
        write_outputs(dest, results)
        p = results["partial"]
        print(f"{len(results['rows'])} rows finished ({p['units_done']} of {p['units_planned']} units; "
              f"{len(p['still_to_run'])} rows still to run) -> {dest / RESULTS_FILE}, {dest / BOARD_FILE}")
        return 0
    results = run_leaderboard(args.out, quick=args.quick, tracks=args.track, hands=args.hand, engines=args.engine,
                              workers=args.workers, manifest=args.manifest)
    out = Path(args.out)
    print(f"{len(results['rows'])} rows ({len(results['skipped'])} not run) -> {out / RESULTS_FILE}, "
          f"{out / BOARD_FILE}")
    for s in results["skipped"]:
        print(f"not run: {s['track']} {s['policy']} ({s['hand']}): {s['reason']}")
    return 0
