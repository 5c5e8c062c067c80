"""``scoop-gym experiment`` and ``pipeline``: the method's experiments on novel objects, and the whole chain."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from scoop_gym.cli.common import add_engine_arg, check_positive, check_positives
from scoop_gym.runlock import exclusive_run
from scoop_gym.sim import ENGINES

PIPELINE_RUNS = ("design", "data", "novel-data")
"""The resumable runs inside a pipeline folder (design, collect, collect of the novel objects), locked with it."""


def add_commands(sub) -> None:
    _add_experiment(sub)
    _add_pipeline(sub)


def _add_experiment(sub) -> None:
    p = sub.add_parser("experiment", help="Exp 1, 2 or 3 on novel objects: a report with plots",
                       description="Exp 1: predicted vs measured success per scoop on a sphere, a cylinder and a "
                                   "box (novel_sphere, novel_cylinder, novel_box). Exp 2: the selected scoop vs the "
                                   "original scoop (SSG). Exp 3: the selected scoop vs no scoop from a hand pose "
                                   "[x, y, z, yaw] optimized per object (SoftHand; runs trials, resumes). Writes "
                                   "report.md, result.json and result.png. Exp 3's no-scoop trials run on the "
                                   "engine of the TEST dataset.")
    p.add_argument("number", type=int, choices=(1, 2, 3), help="which experiment")
    p.add_argument("--model", required=True, help="checkpoint from scoop-gym train-selector")
    p.add_argument("--train", required=True, help="the dataset the selector was trained on")
    p.add_argument("--test", required=True, help="a dataset of novel scenes, same hand and scoops "
                                                 "(scoop-gym collect --objects novel)")
    p.add_argument("--objects", default=None,
                   help="Exp 1: comma list of test objects (default: novel_sphere,novel_cylinder,novel_box)")
    p.add_argument("--reference", default="OS", help="Exp 2: the scoop to compare with (default: OS)")
    p.add_argument("--pose-candidates", type=int, default=24, help="Exp 3: poses tried per object (default: 24)")
    p.add_argument("--pose-trials", type=int, default=3, help="Exp 3: trials per pose in round one (default: 3)")
    p.add_argument("--seed", type=int, default=0, help="Exp 3: seed of the pose search (default: 0)")
    p.add_argument("--workers", type=int, default=None, help="Exp 3: processes (default: all cores)")
    p.add_argument("--engine", default=None, choices=ENGINES,
                   help="Exp 3: the physics engine of the no-scoop trials; it must be the one TEST was collected "
                        "on (default: TEST's)")
    p.add_argument("--out", default=None, help="output folder (default: TEST/expN)")
    p.set_defaults(func=cmd_experiment)


def cmd_experiment(args: argparse.Namespace) -> int:
    from scoop_gym.agents.experiments import experiments as ex
    from scoop_gym.agents.experiments.no_scoop import PoseSearchSettings
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.train import load_checkpoint
    from scoop_gym.trials import default_workers

    check_positives(args, "--pose-candidates", "--pose-trials", "--workers")
    model, meta = load_checkpoint(args.model)
    train, test = load_dataset(args.train), load_dataset(args.test)
    measured_on = test.settings.get("engine", "pybullet")
    if args.engine is not None and args.engine != measured_on:
        raise ValueError(f"--engine {args.engine}: {args.test} was collected on {measured_on}; Exp 3 compares "
                         "with its scoops' rates on the same engine")
    out = Path(args.out) if args.out else Path(args.test) / f"exp{args.number}"
    common = {"model_scoops": meta.get("scoop_names")}
    with exclusive_run(out):  # one writer per folder: Exp 3 appends its trials to logs there
        if args.number == 1:
            objects = (tuple(o.strip() for o in args.objects.split(",") if o.strip()) if args.objects
                       else ex.PROTOTYPES)
            result = ex.exp1(model, train, test, args.test, objects=objects, **common)
        elif args.number == 2:
            result = ex.exp2(model, train, test, args.test, reference=args.reference, **common)
        else:
            search = PoseSearchSettings(candidates=args.pose_candidates, trials=args.pose_trials, seed=args.seed)
            result = ex.exp3(model, train, test, args.test, out, search=search,
                             workers=args.workers or default_workers(), progress=True, **common)
        report = ex.write(result, out)
    print(report.read_text(encoding="utf-8"))
    print(f"-> {out}")
    return 0


def _add_pipeline(sub) -> None:
    p = sub.add_parser("pipeline", help="the whole method: design, cluster, collect, train, select on novel objects",
                       description="Design scoops for object-wall pairs, cluster them into a catalog, collect "
                                   "selector data, train the CNN, and score its picks on the novel objects "
                                   "against the baselines and the original scoop; OUT/report.md sums it up. "
                                   "--quick shrinks every budget to a few minutes on 2 cores. Resumes.")
    p.add_argument("--hand", default="ssg", help="ssg or softhand (default: ssg)")
    p.add_argument("--quick", action="store_true", help="small budgets: a few minutes on 2 cores")
    p.add_argument("--seed", type=int, default=0, help="seed of every step (default: 0)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    add_engine_arg(p, "the dynamic steps (datasets, Exp 3)")
    p.add_argument("--out", default=None, help="run folder (default: runs/pipeline-HAND[-mujoco][-quick])")
    p.set_defaults(func=cmd_pipeline)


def cmd_pipeline(args: argparse.Namespace) -> int:
    from scoop_gym.agents.pipeline import run_pipeline
    from scoop_gym.design import check_hand
    from scoop_gym.trials import default_workers

    hand = check_hand(args.hand)
    check_positive("--workers", args.workers)
    engine = "" if args.engine == "pybullet" else f"-{args.engine}"
    out = Path(args.out) if args.out else Path("runs") / f"pipeline-{hand}{engine}{'-quick' if args.quick else ''}"
    # One writer per pipeline folder, and per design or dataset run in it (design, collect may be pointed there).
    with contextlib.ExitStack() as locks:
        for folder in (out, *(out / sub for sub in PIPELINE_RUNS)):
            locks.enter_context(exclusive_run(folder))
        run_pipeline(hand, out, quick=args.quick, seed=args.seed, workers=args.workers or default_workers(),
                     engine=args.engine)
    print((out / "report.md").read_text(encoding="utf-8"))
    print(f"-> {out}")
    return 0
