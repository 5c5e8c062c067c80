"""``scoop-gym bench``: throughput figures of this machine (:mod:`scoop_gym.bench`, SPEC §6)."""

from __future__ import annotations

import argparse

from scoop_gym.cli.common import add_solver_args, solver_from_args
from scoop_gym.grasp.quality import DEFAULT_QUALITY, QUALITY_METRICS
from scoop_gym.sim import ENGINES


def add_commands(sub) -> None:
    p = sub.add_parser("bench", help="measure trial throughput, env overhead and pool scaling",
                       description="Benchmarks of SPEC §6 on this machine (medians of repeats).")
    p.add_argument("--quick", action="store_true", help="fewer trials and repeats (about a minute)")
    p.add_argument("--what", default="trials,design",
                   help="comma list: trials (dynamic trials, env overhead, trials on the training objects, pool), "
                        "design (quasi-static evaluator, GA per pair, design pool) and/or rl (PPO's training env "
                        "steps/s per core on ScoopGrasp-v0, both hands) (default: trials,design)")
    add_solver_args(p, "the trial benchmarks")
    p.add_argument("--engine", default="pybullet", choices=(*ENGINES, "both"),
                   help="physics engine of the trial and rl benchmarks; both: each through every measure in one run, "
                        "with MuJoCo's rate over PyBullet's (default: pybullet)")
    p.add_argument("--quality", default=DEFAULT_QUALITY,
                   help=f"quasi-static index of the design benchmarks: {', '.join(QUALITY_METRICS)} "
                        f"(default: {DEFAULT_QUALITY})")
    p.add_argument("--out", default=None, help="also write the figures to this JSON file")
    p.set_defaults(func=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    from scoop_gym import bench
    from scoop_gym.atomic import atomic_write_json

    what = [w.strip() for w in args.what.split(",") if w.strip()]
    unknown = sorted(set(what) - {"trials", "design", "rl"})
    if unknown or not what:
        raise ValueError(f"--what: expected a comma list of trials, design and rl, got {args.what!r}")
    solver = solver_from_args(args)  # checked before anything runs
    if args.quality not in QUALITY_METRICS:
        raise ValueError(f"--quality: expected one of {', '.join(QUALITY_METRICS)}, got {args.quality!r}")
    result: dict = {"machine": bench.machine_info()}
    engines = ENGINES if args.engine == "both" else (args.engine,)
    if "trials" in what:
        result.update(bench.run(quick=args.quick, solver=solver, engines=engines))
    if "design" in what:
        from scoop_gym.agents.design import bench as design_bench

        result["design"] = design_bench.run(quick=args.quick, cores=result["machine"]["cores"],
                                            quality=args.quality)
    if "rl" in what:
        from scoop_gym.agents.rl import throughput

        result["rl"] = throughput.run(quick=args.quick, engines=engines)
        print(throughput.format_report(result["rl"]))
    if args.out:
        atomic_write_json(args.out, result)
        print(f"-> {args.out}")
    return 0
