"""The ``scoop-gym`` command line: one console script, one subcommand per task.

Subcommands (``scoop-gym <command> --help`` lists each one's options):

* ``evaluate`` — scripted scoop grasp trials per (scoop, object), success rates to JSON.
* ``design`` — a designed scoop per object–wall pair (GA on GII), resumable.
* ``fidelity`` — rank correlation of the quasi-static objective with dynamic success.
* ``collect`` — voxel grids of random scenes labelled with every scoop's success rate (selector data).
* ``train-selector`` — the VoxNet-style CNN on a collected dataset; ``select`` — its scoop per object;
  ``evaluate-selector`` — its picks on new scenes against random, best-on-average, nearest-neighbour, oracle.
* ``experiment 1|2|3`` — the method's experiments on novel objects, each a report with plots.
* ``pipeline`` — the whole chain, design to selection on novel objects (``--quick``: a few minutes).
* ``demo`` — one rendered trial: PNG frames and an animated GIF.
* ``export-stl`` — a print-ready STL of a catalog scoop.
* ``bench`` — throughput figures for this machine (SPEC §6).
* ``validate`` — simulator checks: outcome agreement with a finer physics step, memory over resets.
* ``cluster`` — GMM + BIC over a design run's feasible designs: the scoop catalog, STLs, figures.
* ``train`` — a stable-baselines3 agent (PPO, SAC) on an env into a run folder; ``eval`` — a run or a
  reference policy (scripted, random, CNN, GA, ...) on fresh episodes, success with a Wilson interval.

Bad names and values exit with status 2 and one line ``scoop-gym: error: ...`` on stderr.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from scoop_gym.atomic import atomic_write_bytes, atomic_write_json

PROG = "scoop-gym"
EXIT_USAGE = 2  # argparse's status for bad arguments; used for every bad name or value


# -- helpers ----------------------------------------------------------------------------------------
def parse_wall_angles(text: str | None) -> list[float] | None:
    """Parse ``--wall-angles``.

    Args:
        text: ``None`` (angles drawn per trial); an integer ``K`` (``K`` evenly spaced angles
            ``2πk/K``, k = 0..K-1, in [0, 2π)); or a comma list of angles in rad (``"0,0.8,1.6"``;
            one number with a decimal point, ``"0.8"``, is a single angle).

    Raises:
        ValueError: Not a positive integer or a list of finite numbers.
    """
    if text is None:
        return None
    tokens = [t.strip() for t in str(text).split(",") if t.strip()]
    if not tokens:
        raise ValueError(f"--wall-angles: expected an integer count or a comma list of radians, got {text!r}")
    if len(tokens) == 1 and tokens[0].lstrip("+").isdigit():
        k = int(tokens[0])
        if k < 1:
            raise ValueError(f"--wall-angles: the number of angles must be >= 1, got {k}")
        return [2.0 * math.pi * i / k for i in range(k)]
    angles = []
    for tok in tokens:
        try:
            a = float(tok)
        except ValueError:
            raise ValueError(f"--wall-angles: {tok!r} is not a number (radians)") from None
        if not math.isfinite(a):
            raise ValueError(f"--wall-angles: angles must be finite, got {tok!r}")
        angles.append(a)
    return angles


def _check_gap(gap: float | None) -> float | None:
    if gap is not None and not (math.isfinite(gap) and gap >= 0.0):
        raise ValueError(f"--gap: the object-to-wall distance must be a finite number of m >= 0, got {gap}")
    return gap


def _check_positive(name: str, value: int | None) -> None:
    if value is not None and value < 1:
        raise ValueError(f"{name} must be >= 1, got {value}")


def _short(name: str, width: int) -> str:
    return name if len(name) <= width else name[: width - 1] + "~"


def format_table(rows: Sequence[dict]) -> str:
    """Success rates as a scoop × object table plus a per-scoop mean (rows of ``summarize``).

    Several hands in ``rows`` give one block per hand.
    """
    blocks = []
    hands = list(dict.fromkeys(r["hand"] for r in rows))
    for hand in hands:
        hand_rows = [r for r in rows if r["hand"] == hand]
        scoops = list(dict.fromkeys(r["scoop"] for r in hand_rows))
        objects = list(dict.fromkeys(r["object"] for r in hand_rows))
        rate = {(r["scoop"], r["object"]): r["success_rate"] for r in hand_rows}
        counts = {(r["scoop"], r["object"]): (r["successes"], r["trials"]) for r in hand_rows}
        col = max(5, min(12, max(len(o) for o in objects)))
        first = max(len(hand), *(len(s) for s in scoops))
        names = " ".join(f"{_short(o, col):>{col}}" for o in objects)
        header = f"{hand:<{first}} {names} {'mean':>{col}}"
        lines = [header, "-" * len(header)]
        for s in scoops:
            cells = [f"{rate[(s, o)]:>{col}.0%}" if (s, o) in rate else f"{'-':>{col}}" for o in objects]
            ok = sum(counts[(s, o)][0] for o in objects if (s, o) in counts)
            total = sum(counts[(s, o)][1] for o in objects if (s, o) in counts)
            mean = ok / total if total else float("nan")
            lines.append(f"{s:<{first}} " + " ".join(cells) + f" {mean:>{col}.0%}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)


# -- evaluate ---------------------------------------------------------------------------------------
def _add_backend_args(p) -> None:
    """``--backend`` and ``--address``: where long runs' tasks execute (scoop_gym.parallel)."""
    from scoop_gym.parallel import BACKENDS

    p.add_argument("--backend", default="process", choices=BACKENDS,
                   help="process (a local pool) or ray (Ray tasks; needs the ray extra) (default: process)")
    p.add_argument("--address", default=None,
                   help="with --backend ray: the cluster to join ('auto', 'ray://HOST:10001'); default: start "
                        "a local Ray instance with --workers CPUs")


def _add_evaluate(sub) -> None:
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
    _add_backend_args(p)
    p.add_argument("--no-randomize", action="store_true", help="nominal pose, friction and mass")
    _add_solver_args(p, "the trials")
    p.add_argument("--out", default=None,
                   help="results JSON (default: runs/evaluate-HAND-seedS/results.json)")
    p.set_defaults(func=cmd_evaluate)


def cmd_evaluate(args: argparse.Namespace) -> int:
    from scoop_gym.design import CATALOGS, NO_SCOOP_NAME, check_hand
    from scoop_gym.sim.bullet import SolverSettings
    from scoop_gym.trials import run_trials, summarize

    hand = check_hand(args.hand)
    _check_positive("--trials", args.trials)
    _check_positive("--workers", args.workers)
    gap = _check_gap(args.gap)
    angles = parse_wall_angles(args.wall_angles)
    scoops = args.scoops if args.scoops is not None else ",".join([*CATALOGS[hand], NO_SCOOP_NAME])
    out = Path(args.out) if args.out else Path("runs") / f"evaluate-{hand}-seed{args.seed}" / "results.json"
    # Each finished trial goes to a log beside the results: re-running the command resumes.
    log = out.with_name(out.stem + ".trials.jsonl")
    out.parent.mkdir(parents=True, exist_ok=True)
    solver = _solver_from_args(args)
    if solver == SolverSettings():
        solver = None  # the env's own settings: the same trial keys as every run that passes no solver
    outcomes = run_trials(hand, scoops, args.objects, trials=args.trials, seed=args.seed, wall_angles=angles,
                          gap=gap, workers=args.workers, progress=True, randomize=not args.no_randomize, log=log,
                          backend=args.backend, address=args.address, solver=solver)
    rows = summarize(outcomes)
    atomic_write_json(out, rows)
    print(format_table(rows))
    physics = "" if solver is None else f" at {solver.label}"
    print(f"\n{len(outcomes)} trials{physics} -> {out} (trial log: {log})")
    return 0


# -- design -----------------------------------------------------------------------------------------
def _add_design(sub) -> None:
    p = sub.add_parser("design", help="optimize a scoop per object-wall pair (genetic algorithm on GII)",
                       description="For every object of OBJECTS and ORIENTATIONS random wall directions, "
                                   "optimize the design x = [dx, dy, l, w, gamma_s, gamma_h] and append one "
                                   "JSON row per pair to OUT/designs.jsonl. Re-running the same command "
                                   "resumes; OUT/run.json keeps the settings.")
    p.add_argument("--hand", required=True, help="ssg or softhand")
    p.add_argument("--objects", default="design",
                   help="built-in set name, object names as a comma list, or a YAML path (default: design)")
    p.add_argument("--exclude", default=None, metavar="OBJECTS",
                   help="leave these objects out (a set name, comma list or YAML): held out for evaluation")
    p.add_argument("--orientations", type=int, default=6, help="wall directions per object (default: 6)")
    p.add_argument("--seed", type=int, default=0, help="seed of the wall directions and optimizers (default: 0)")
    p.add_argument("--optimizer", default="ga", help="ga, random or cmaes (default: ga)")
    p.add_argument("--objective", default="gii",
                   help="gii (quasi-static: quality + 1/(1 + misalignment)) or rollout (success rate of "
                        "dynamic trials; slow) (default: gii)")
    p.add_argument("--quality", default="gii", help="quasi-static index: gii, min_singular_value, ferrari_canny")
    p.add_argument("--population", type=int, default=100, help="GA population / random-search batch (default: 100)")
    p.add_argument("--budget", type=int, default=1600,
                   help="objective evaluations for random search and CMA-ES (default: 1600)")
    p.add_argument("--budget-match", default=None, metavar="GA_RUN",
                   help="random/cmaes: give each pair the evaluations the GA run in GA_RUN spent on it")
    p.add_argument("--stall-generations", type=int, default=3,
                   help="GA: stop when the best gained < --tolerance over this many generations (default: 3)")
    p.add_argument("--tolerance", type=float, default=1e-3, help="GA stall tolerance (default: 0.001)")
    p.add_argument("--rollout-trials", type=int, default=3, help="trials per design with --objective rollout")
    p.add_argument("--limit", type=int, default=None, help="design only the first N pairs")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    _add_backend_args(p)
    p.add_argument("--out", required=True, help="run folder")
    p.set_defaults(func=cmd_design)


def cmd_design(args: argparse.Namespace) -> int:
    import statistics

    from scoop_gym.agents.design.runner import DesignSettings, run_design
    from scoop_gym.design import check_hand
    from scoop_gym.objects import resolve_objects
    from scoop_gym.trials import default_workers

    hand = check_hand(args.hand)
    for name in ("--orientations", "--population", "--budget", "--rollout-trials", "--workers", "--limit",
                 "--stall-generations"):
        _check_positive(name, getattr(args, name[2:].replace("-", "_")))
    settings = DesignSettings(hand=hand, optimizer=args.optimizer, objective=args.objective, quality=args.quality,
                              seed=args.seed, orientations=args.orientations, budget=args.budget,
                              population=args.population, rollout_trials=args.rollout_trials,
                              budget_match=args.budget_match, stall_generations=args.stall_generations,
                              tolerance=args.tolerance)
    objects = resolve_objects(args.objects)
    if args.exclude is not None:
        excluded = {o.name for o in resolve_objects(args.exclude)}
        objects = [o for o in objects if o.name not in excluded]
        if not objects:
            raise ValueError(f"--exclude {args.exclude!r} leaves no object of {args.objects!r}")
    workers = args.workers or default_workers()
    rows = run_design(settings, objects, args.out, workers=workers, progress=True, limit=args.limit,
                      backend=args.backend, address=args.address)
    feasible = [r for r in rows if r["feasible"]]
    print(f"{len(rows)} pairs -> {Path(args.out) / 'designs.jsonl'}; {len(feasible)} feasible")
    if rows:
        print(f"median objective {statistics.median(r['objective'] for r in rows):.3f}, "
              f"median GII {statistics.median(r['gii'] for r in rows):.3f}, "
              f"median generations {statistics.median(r['generations'] for r in rows):g}, "
              f"median {statistics.median(r['seconds'] for r in rows):.2f} s per pair")
    return 0


# -- collect ----------------------------------------------------------------------------------------
def _add_collect(sub) -> None:
    p = sub.add_parser("collect", help="collect voxel grids labelled with every scoop's success rate",
                       description="For ENTRIES random scenes per object (wall direction and object yaw "
                                   "uniform), store the depth camera's voxel grid (plus AUGMENT augmented "
                                   "copies) and each scoop's success over TRIALS scripted trials to "
                                   "OUT/entries.jsonl. Resumes; OUT/dataset.json keeps the settings.")
    p.add_argument("--hand", required=True, help="ssg or softhand")
    p.add_argument("--scoops", default=None,
                   help="scoop names, none, or catalog JSON paths (default: the hand's catalog, e.g. 1A,1B,1C,OS)")
    p.add_argument("--objects", default="training", help="set name, comma list or YAML (default: training)")
    p.add_argument("--entries", type=int, default=10, help="scenes per object (default: 10)")
    p.add_argument("--trials", type=int, default=3, help="trials per scoop and scene (default: 3)")
    p.add_argument("--augment", type=int, default=2, help="augmented copies per grid (default: 2)")
    p.add_argument("--seed", type=int, default=0, help="seed of the scenes (default: 0)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    _add_backend_args(p)
    p.add_argument("--out", required=True, help="dataset folder")
    p.set_defaults(func=cmd_collect)


def cmd_collect(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.collect import CollectSettings, collect
    from scoop_gym.design import CATALOGS, check_hand
    from scoop_gym.trials import default_workers

    hand = check_hand(args.hand)
    for name in ("--entries", "--trials", "--workers"):
        _check_positive(name, getattr(args, name[2:]))
    if args.augment < 0:
        raise ValueError(f"--augment must be >= 0, got {args.augment}")
    scoops = args.scoops or ",".join(CATALOGS[hand])
    settings = CollectSettings(hand=hand, scoops=scoops, objects=args.objects, entries_per_object=args.entries,
                               trials=args.trials, augment=args.augment, seed=args.seed)
    n = collect(settings, args.out, workers=args.workers or default_workers(), progress=True, backend=args.backend,
                address=args.address)
    print(f"{n} scenes -> {Path(args.out) / 'entries.jsonl'}")
    return 0


# -- train-selector / select ------------------------------------------------------------------------
def _add_train_selector(sub) -> None:
    p = sub.add_parser("train-selector", help="train the VoxNet-style CNN that predicts each scoop's success",
                       description="Fit the 3-D CNN of SPEC §2 (sigmoid outputs, BCE, Adam) to a collected "
                                   "dataset; a seeded validation split of whole scenes drives early stopping. "
                                   "Writes the checkpoint (weights_only-loadable) and a learning-curve PNG.")
    p.add_argument("data", metavar="DATA", help="dataset folder written by scoop-gym collect")
    p.add_argument("--out", required=True, help="checkpoint path, e.g. runs/ssg/selector.pt")
    p.add_argument("--seed", type=int, default=0, help="seed of split, shuffles and weights (default: 0)")
    p.add_argument("--epochs", type=int, default=200, help="most epochs (default: 200; early stopping ends sooner)")
    p.add_argument("--patience", type=int, default=15, help="epochs without a better validation loss (default: 15)")
    p.add_argument("--batch-size", type=int, default=32, help="grids per Adam step (default: 32)")
    p.add_argument("--lr", type=float, default=1e-3, help="Adam learning rate (default: 0.001)")
    p.add_argument("--val-fraction", type=float, default=0.2, help="share of scenes held out (default: 0.2)")
    p.set_defaults(func=cmd_train_selector)


def cmd_train_selector(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.train import fit_report, learning_curve_png, save_checkpoint, train_selector

    for name in ("--epochs", "--patience", "--batch-size"):
        _check_positive(name, getattr(args, name[2:].replace("-", "_")))
    data = load_dataset(args.data)
    result = train_selector(data.X, data.Y, groups=data.groups, seed=args.seed, epochs=args.epochs,
                            batch_size=args.batch_size, lr=args.lr, val_fraction=args.val_fraction,
                            patience=args.patience, progress=True)
    meta = result.meta(scoop_names=data.scoops, hand=data.hand, dataset=str(args.data),
                       catalog=data.settings.get("catalog"), scenes=int(data.groups.max()) + 1)
    out = save_checkpoint(args.out, result.model, meta)
    curve = Path(out).with_suffix(".png")
    atomic_write_bytes(curve, learning_curve_png(result.history, f"{data.hand} selector"))
    print(fit_report(result))
    print(f"-> {out} (learning curve: {curve})")
    return 0


def _add_select(sub) -> None:
    p = sub.add_parser("select", help="pick the scoop for objects with a trained selector",
                       description="For SCENES random scenes per object (wall direction and object yaw drawn "
                                   "from SEED), look with the depth camera, predict every scoop's success and "
                                   "print the best; rows go to OUT as JSON.")
    p.add_argument("--model", required=True, help="checkpoint from scoop-gym train-selector")
    p.add_argument("--objects", required=True, help="set name, comma list or YAML of objects")
    p.add_argument("--hand", default=None, help="check that the model is for this hand")
    p.add_argument("--scenes", type=int, default=1, help="scenes per object (default: 1)")
    p.add_argument("--seed", type=int, default=0, help="seed of the scenes (default: 0)")
    p.add_argument("--out", default=None, help="JSON rows (default: next to the model, select.json)")
    p.set_defaults(func=cmd_select)


def cmd_select(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.collect import make_entries
    from scoop_gym.agents.selector.predict import select
    from scoop_gym.agents.selector.train import load_checkpoint
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
    from scoop_gym.objects import resolve_objects

    _check_positive("--scenes", args.scenes)
    model, meta = load_checkpoint(args.model)
    hand, names = meta.get("hand"), meta.get("scoop_names")
    if hand is None or names is None:
        raise ValueError(f"{args.model} does not say which hand and scoops it predicts for")
    if args.hand is not None and args.hand.strip().lower() != hand:
        raise ValueError(f"{args.model} is a {hand} selector, not {args.hand}")
    env = ScoopGraspEnv(hand=hand, scoop=None, obs_mode="voxel")
    rows = []
    try:
        for entry in make_entries(resolve_objects(args.objects), args.scenes, args.seed):
            obs, _ = env.reset(seed=entry.seed, options={"object": entry.obj, "wall_angle": entry.wall_angle,
                                                         "object_yaw": entry.object_yaw})
            best, rates = select(model, obs["voxels"], names)[0]
            rows.append({"object": entry.obj.name, "scene": entry.key, "wall_angle": entry.wall_angle,
                         "object_yaw": entry.object_yaw, "seed": entry.seed, "selected": best,
                         "predicted": rates})
    finally:
        env.close()
    width = max(len(r["scene"]) for r in rows)
    print(f"{'scene':<{width}} selected " + " ".join(f"{n:>8}" for n in names))
    for r in rows:
        print(f"{r['scene']:<{width}} {r['selected']:>8} " + " ".join(f"{r['predicted'][n]:>8.0%}" for n in names))
    out = Path(args.out) if args.out else Path(args.model).with_name("select.json")
    atomic_write_json(out, rows)
    print(f"-> {out}")
    return 0


def _add_evaluate_selector(sub) -> None:
    p = sub.add_parser("evaluate-selector", help="score a selector's picks on new scenes against baselines",
                       description="On the scenes of TEST (a collected dataset, e.g. of the novel objects), "
                                   "compare the CNN's pick with random, best-on-average, nearest neighbour on "
                                   "object dimensions and the oracle: top-1 agreement, regret, success.")
    p.add_argument("--model", required=True, help="checkpoint from scoop-gym train-selector")
    p.add_argument("--train", required=True, help="the dataset the selector was trained on")
    p.add_argument("--test", required=True, help="a dataset of new scenes, same hand and scoops")
    p.add_argument("--reference", default=None,
                   help="compare the selected scoop with this one (default: the hand's original, OS on the SSG, "
                        "or none on the SoftHand, when the catalog has it)")
    p.add_argument("--out", default=None, help="output folder (default: TEST/selection)")
    p.set_defaults(func=cmd_evaluate_selector)


def cmd_evaluate_selector(args: argparse.Namespace) -> int:
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.evaluate import evaluate_selection, plot_png, report
    from scoop_gym.agents.selector.train import load_checkpoint
    from scoop_gym.atomic import atomic_write_text
    from scoop_gym.design import NO_SCOOP_NAME, ORIGINAL_SCOOP

    model, meta = load_checkpoint(args.model)
    train, test = load_dataset(args.train), load_dataset(args.test)
    if meta.get("scoop_names") != test.scoops:
        raise ValueError(f"{args.model} predicts {meta.get('scoop_names')}, the test data has {test.scoops}")
    reference = args.reference
    if reference is None:
        original = ORIGINAL_SCOOP.get(test.hand) or NO_SCOOP_NAME
        reference = original if original in test.scoops else None
    result = evaluate_selection(model, train, test, reference=reference)
    out = Path(args.out) if args.out else Path(args.test) / "selection"
    atomic_write_json(out / "selection.json", result)
    atomic_write_text(out / "selection.md", report(result))
    atomic_write_bytes(out / "selection.png", plot_png(result))
    print(report(result))
    print(f"-> {out}")
    return 0


# -- experiment -------------------------------------------------------------------------------------
def _add_experiment(sub) -> None:
    p = sub.add_parser("experiment", help="Exp 1, 2 or 3 on novel objects: a report with plots",
                       description="Exp 1: predicted vs measured success per scoop on a sphere, a cylinder and a "
                                   "box (novel_sphere, novel_cylinder, novel_box). Exp 2: the selected scoop vs the "
                                   "original scoop (SSG). Exp 3: the selected scoop vs no scoop from a hand pose "
                                   "[x, y, z, yaw] optimized per object (SoftHand; runs trials, resumes). Writes "
                                   "report.md, result.json and result.png.")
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
    p.add_argument("--out", default=None, help="output folder (default: TEST/expN)")
    p.set_defaults(func=cmd_experiment)


def cmd_experiment(args: argparse.Namespace) -> int:
    from scoop_gym.agents.experiments import experiments as ex
    from scoop_gym.agents.experiments.no_scoop import PoseSearchSettings
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.train import load_checkpoint
    from scoop_gym.trials import default_workers

    for name in ("--pose-candidates", "--pose-trials", "--workers"):
        _check_positive(name, getattr(args, name[2:].replace("-", "_")))
    model, meta = load_checkpoint(args.model)
    train, test = load_dataset(args.train), load_dataset(args.test)
    out = Path(args.out) if args.out else Path(args.test) / f"exp{args.number}"
    common = {"model_scoops": meta.get("scoop_names")}
    if args.number == 1:
        objects = tuple(o.strip() for o in args.objects.split(",") if o.strip()) if args.objects else ex.PROTOTYPES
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


# -- pipeline ---------------------------------------------------------------------------------------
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
    p.add_argument("--out", default=None, help="run folder (default: runs/pipeline-HAND[-quick])")
    p.set_defaults(func=cmd_pipeline)


def cmd_pipeline(args: argparse.Namespace) -> int:
    from scoop_gym.agents.pipeline import run_pipeline
    from scoop_gym.design import check_hand
    from scoop_gym.trials import default_workers

    hand = check_hand(args.hand)
    _check_positive("--workers", args.workers)
    out = Path(args.out) if args.out else Path("runs") / f"pipeline-{hand}{'-quick' if args.quick else ''}"
    run_pipeline(hand, out, quick=args.quick, seed=args.seed, workers=args.workers or default_workers())
    print((out / "report.md").read_text(encoding="utf-8"))
    print(f"-> {out}")
    return 0


# -- fidelity ---------------------------------------------------------------------------------------
def _add_fidelity(sub) -> None:
    p = sub.add_parser("fidelity", help="measure how well the quasi-static objective predicts dynamic success",
                       description="For PAIRS pairs of a design run, score the run's design, every catalog "
                                   "scoop and RANDOM random designs quasi-statically and by TRIALS dynamic "
                                   "trials; write rank correlations to OUT/fidelity.{json,md,png}. Resumes.")
    p.add_argument("run", metavar="RUN", help="design run folder holding designs.jsonl")
    p.add_argument("--pairs", type=int, default=50, help="pairs sampled evenly from the run (default: 50)")
    p.add_argument("--random", type=int, default=2, help="random designs per pair (default: 2)")
    p.add_argument("--trials", type=int, default=5, help="dynamic trials per combination (default: 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of trial 0 and the random designs (default: 0)")
    p.add_argument("--objects", default="design", help="where the run's objects are found (default: design)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--out", default=None, help="output folder (default: RUN/fidelity)")
    p.set_defaults(func=cmd_fidelity)


def cmd_fidelity(args: argparse.Namespace) -> int:
    from scoop_gym.agents.design.fidelity import report, run_fidelity
    from scoop_gym.trials import default_workers

    for name in ("--pairs", "--trials", "--workers"):
        _check_positive(name, getattr(args, name[2:]))
    if args.random < 0:
        raise ValueError(f"--random must be >= 0, got {args.random}")
    summary = run_fidelity(args.run, pairs=args.pairs, random_designs=args.random, trials=args.trials,
                           seed=args.seed, workers=args.workers or default_workers(), progress=True,
                           out=args.out, objects=args.objects)
    print(report(summary))
    return 0


# -- demo -------------------------------------------------------------------------------------------
def _add_demo(sub) -> None:
    p = sub.add_parser("demo", help="render one scripted trial to PNG frames and an animated GIF",
                       description="Run one scripted scoop grasp with rendering; save every k-th frame as "
                                   "PNG and all saved frames as grasp.gif in OUT.")
    p.add_argument("--hand", default="ssg", help="ssg or softhand (default: ssg)")
    p.add_argument("--scoop", default="original",
                   help="catalog name, 'original' or 'none' (default: the hand's original scoop, none on "
                        "the SoftHand)")
    p.add_argument("--object", default="cracker_box", help="built-in object name (default: cracker_box)")
    p.add_argument("--wall-angle", type=float, default=None, help="wall angle, rad (default: from the seed)")
    p.add_argument("--gap", type=float, default=None, help="object-to-wall distance, m (default: randomized)")
    p.add_argument("--seed", type=int, default=0, help="episode seed (default: 0)")
    p.add_argument("--every", type=int, default=3, help="save every k-th control step (default: 3)")
    p.add_argument("--max-frames", type=int, default=None,
                   help="stop rendering after this many frames; the trial still runs to its end")
    p.add_argument("--out", default=None, help="output folder (default: runs/demo-HAND-SCOOP-OBJECT-seedS)")
    p.set_defaults(func=cmd_demo)


def cmd_demo(args: argparse.Namespace) -> int:
    import numpy as np
    from PIL import Image

    from scoop_gym.control.scripted import ScoopGraspController
    from scoop_gym.design import NO_SCOOP_NAME, ORIGINAL_SCOOP, check_hand, resolve_scoop
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    hand = check_hand(args.hand)
    _check_positive("--every", args.every)
    _check_positive("--max-frames", args.max_frames)
    gap = _check_gap(args.gap)
    if args.wall_angle is not None and not math.isfinite(args.wall_angle):
        raise ValueError(f"--wall-angle must be finite, got {args.wall_angle}")
    scoop_arg = None if args.scoop.strip().lower() == NO_SCOOP_NAME else args.scoop
    if scoop_arg is not None and scoop_arg.strip().lower() == "original" and ORIGINAL_SCOOP[hand] is None:
        scoop_arg = None  # the SoftHand's "original" is no scoop
    design = resolve_scoop(hand, scoop_arg)
    scoop_name = NO_SCOOP_NAME if design is None else (design.name or "custom")
    default_out = Path("runs") / f"demo-{hand}-{scoop_name}-{args.object}-seed{args.seed}"
    out = Path(args.out) if args.out else default_out

    env = ScoopGraspEnv(hand=hand, scoop=design, object=args.object, wall_angle=args.wall_angle, gap=gap,
                        render_mode="rgb_array")
    frames: list[np.ndarray] = []

    def grab(step: int) -> None:
        if step % args.every == 0 and (args.max_frames is None or len(frames) < args.max_frames):
            frames.append(env.render())

    try:
        obs, info = env.reset(seed=args.seed)
        controller = ScoopGraspController(env.control_dt)
        steps = 0
        grab(steps)
        while True:
            obs, _, terminated, truncated, info = env.step(controller(obs))
            steps += 1
            grab(steps)
            if terminated or truncated:
                break
    finally:
        env.close()

    out.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(np.ascontiguousarray(f)) for f in frames]
    for i, img in enumerate(images):
        img.save(out / f"frame_{i:04d}.png")
    gif = out / "grasp.gif"
    if images:
        tmp = out / ".grasp.gif.tmp"
        frame_ms = max(20, int(round(1000 * env.control_dt * args.every)))
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=frame_ms, loop=0)
        os.replace(tmp, gif)
    summary = {"hand": hand, "scoop": scoop_name, "object": info["object"], "seed": args.seed,
               "wall_angle": info["wall_angle"], "gap": info["gap"], "success": bool(info["is_success"]),
               "failure_reason": info["failure_reason"], "final_phase": info["phase"], "steps": steps,
               "frames": len(images)}
    atomic_write_json(out / "summary.json", summary)
    verdict = "success" if summary["success"] else f"failure ({summary['failure_reason']})"
    print(f"{hand} / {scoop_name} / {info['object']} (wall {info['wall_angle']:.3f} rad, seed {args.seed}): "
          f"{verdict} after {steps} steps; {len(images)} frames -> {gif}")
    return 0


# -- export-stl -------------------------------------------------------------------------------------
def _add_export_stl(sub) -> None:
    p = sub.add_parser("export-stl", help="write a print-ready STL (mm) of a scoop",
                       description="Write the scoop plate with its mounting tab as a watertight STL in mm.")
    p.add_argument("--scoop", required=True,
                   help="catalog name (1A, 2B, OS, ...) or a catalog JSON path (then pick one with --name)")
    p.add_argument("--hand", default=None, help="ssg or softhand (default: inferred from the catalog name)")
    p.add_argument("--name", default=None, help="scoop name inside a catalog JSON")
    p.add_argument("--out", default=None, help="STL file (default: scoop-NAME.stl)")
    p.set_defaults(func=cmd_export_stl)


def _design_for_export(scoop: str, hand: str | None, name: str | None):
    from scoop_gym.design import (
        CATALOGS,
        NO_SCOOP_NAME,
        SUPPORTED_HANDS,
        check_hand,
        load_catalog,
        resolve_scoop,
    )

    if scoop.lower().endswith(".json") or Path(scoop).is_file():
        file_hand, designs = load_catalog(scoop)
        if hand is not None and check_hand(hand) != file_hand:
            raise ValueError(f"--hand {hand!r} does not match catalog {scoop!r}, which is for {file_hand!r}")
        if name is None:
            if len(designs) != 1:
                raise ValueError(f"catalog {scoop!r} holds {len(designs)} scoops; pick one with --name "
                                 f"({', '.join(designs)})")
            name = next(iter(designs))
        if name not in designs:
            raise ValueError(f"--name {name!r} is not in catalog {scoop!r}; names: {', '.join(designs)}")
        return file_hand, name, designs[name]
    if name is not None:
        raise ValueError("--name only applies to a catalog JSON given as --scoop")
    if scoop.strip().lower() == NO_SCOOP_NAME:
        raise ValueError("--scoop 'none' has no part to print")
    if hand is None:
        owners = [h for h in SUPPORTED_HANDS if any(n.lower() == scoop.strip().lower() for n in CATALOGS[h])]
        if len(owners) != 1:
            known = ", ".join(f"{h}: {', '.join(CATALOGS[h])}" for h in SUPPORTED_HANDS)
            why = "is in several catalogs" if owners else "is not a catalog scoop"
            raise ValueError(f"--scoop {scoop!r} {why}; give --hand or a catalog JSON ({known})")
        hand = owners[0]
    hand = check_hand(hand)
    design = resolve_scoop(hand, scoop)
    if design is None:
        raise ValueError(f"--scoop {scoop!r} is no scoop for hand {hand!r}; nothing to print")
    return hand, design.name or scoop, design


def cmd_export_stl(args: argparse.Namespace) -> int:
    import trimesh

    from scoop_gym.design import export_stl

    hand, name, design = _design_for_export(args.scoop, args.hand, args.name)
    out = Path(args.out) if args.out else Path(f"scoop-{name}.stl")
    path = export_stl(design, out)
    mesh = trimesh.load(path, file_type="stl", force="mesh")
    dims = ", ".join(f"{k} {v:g}" for k, v in design.as_mm_deg().items())
    print(f"{hand} scoop {name} ({dims}; mm, deg): {len(mesh.faces)} triangles, "
          f"{mesh.volume / 1e3:.1f} cm^3, watertight={mesh.is_watertight} -> {path}")
    return 0


# -- bench ------------------------------------------------------------------------------------------
def _add_bench(sub) -> None:
    p = sub.add_parser("bench", help="measure trial throughput, env overhead and pool scaling",
                       description="Benchmarks of SPEC §6 on this machine (medians of repeats).")
    p.add_argument("--quick", action="store_true", help="fewer trials and repeats (about a minute)")
    p.add_argument("--what", default="trials,design",
                   help="comma list: trials (dynamic trials, env overhead, pool) and/or design (quasi-static "
                        "evaluator, GA per pair, design pool) (default: both)")
    _add_solver_args(p, "the trial benchmarks")
    p.add_argument("--out", default=None, help="also write the figures to this JSON file")
    p.set_defaults(func=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    from scoop_gym import bench

    what = [w.strip() for w in args.what.split(",") if w.strip()]
    unknown = sorted(set(what) - {"trials", "design"})
    if unknown or not what:
        raise ValueError(f"--what: expected trials and/or design, got {args.what!r}")
    result: dict = {"machine": bench.machine_info()}
    if "trials" in what:
        result.update(bench.run(quick=args.quick, solver=_solver_from_args(args)))
    if "design" in what:
        from scoop_gym.agents.design import bench as design_bench

        result["design"] = design_bench.run(quick=args.quick, cores=result["machine"]["cores"])
    if args.out:
        atomic_write_json(args.out, result)
        print(f"-> {args.out}")
    return 0


def _add_solver_args(p, what: str) -> None:
    """``--hz``, ``--iterations`` and ``--cone-friction``: the physics settings of ``what`` (default: the env's,
    physics version 2: 360 Hz, 50 iterations, friction pyramid)."""
    p.add_argument("--hz", type=int, default=None, help=f"physics rate of {what}, Hz; a multiple of the 40 Hz "
                                                         "control rate (default: the env's, 360)")
    p.add_argument("--iterations", type=int, default=None,
                   help=f"solver iterations per physics step of {what} (default: the env's, 50)")
    p.add_argument("--cone-friction", action="store_true",
                   help="PyBullet's friction cone instead of the env's friction pyramid "
                        "(with --hz 240: physics version 1, behind the figures measured before version 2)")


def _solver_from_args(args: argparse.Namespace):
    """The ``SolverSettings`` of ``--hz``, ``--iterations`` and ``--cone-friction`` (same 40 Hz control rate)."""
    from scoop_gym.sim.bullet import SolverSettings

    default = SolverSettings()
    control_hz = round(1.0 / default.control_dt)
    hz = round(1.0 / default.time_step) if args.hz is None else args.hz
    if hz < control_hz or hz % control_hz:
        raise ValueError(f"--hz must be a multiple of the {control_hz} Hz control rate, got {hz}")
    iterations = default.solver_iterations if args.iterations is None else args.iterations
    _check_positive("--iterations", iterations)
    return SolverSettings(1.0 / hz, iterations, hz // control_hz, args.cone_friction)


# -- validate ---------------------------------------------------------------------------------------
def _add_validate(sub) -> None:
    p = sub.add_parser("validate", help="check the simulator: solver agreement and memory over resets",
                       description="Outcome agreement with a 4x finer physics step over a varied trial list, "
                                   "and resident memory over many resets (docs/results.md).")
    p.add_argument("--what", default="solver,memory", help="comma list of: solver, memory")
    p.add_argument("--trials", type=int, default=1, help="seeds per condition in the solver study")
    _add_solver_args(p, "the settings under test")
    p.add_argument("--resets", type=int, default=2000, help="resets in the memory study")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--out", default=None, help="also write the figures to this JSON file")
    p.set_defaults(func=cmd_validate)


def cmd_validate(args: argparse.Namespace) -> int:
    from scoop_gym import validation

    what = {w.strip() for w in args.what.split(",") if w.strip()}
    unknown = what - {"solver", "memory"}
    if unknown:
        raise ValueError(f"--what takes solver and/or memory, got {sorted(unknown)}")
    result: dict = {}
    if "solver" in what:
        settings = _solver_from_args(args)
        r = validation.solver_agreement(settings, trials=args.trials, workers=args.workers, progress=True)
        result["solver"] = r
        print(f"solver ({settings.label}): {r['trials']} trials, agreement "
              f"{100 * r['agreement']:.1f}% with the 4x finer step ({r['successes']} vs {r['reference_successes']} "
              f"successes; {r['seconds']:.0f} s vs {r['reference_seconds']:.0f} s)")
    if "memory" in what:
        r = validation.reset_memory(resets=args.resets)
        result["memory"] = r
        print(f"memory: {r['resets']} resets, RSS {r['rss_start_mb']:.1f} -> {r['rss_end_mb']:.1f} MiB "
              f"({r['growth_percent']:+.2f}%)")
    if args.out:
        atomic_write_json(args.out, result)
        print(f"-> {args.out}")
    return 0


# -- cluster ----------------------------------------------------------------------------------------
def _add_cluster(sub) -> None:
    p = sub.add_parser("cluster", help="cluster a design run into a printable scoop catalog (GMM + BIC)",
                       description="Fit Gaussian mixtures (K = 1..KMAX, EM initialized by k-means) to the "
                                   "feasible designs of RUN/designs.jsonl, pick K by BIC, and write the "
                                   "cluster means as scoops: catalog.json, one STL per scoop, bic.png, "
                                   "clusters.png and clusters.md in OUT (SPEC §2).")
    p.add_argument("run", metavar="RUN", help="design run folder holding designs.jsonl")
    p.add_argument("--out", default=None, help="output folder (default: RUN/catalog)")
    p.add_argument("--kmax", type=int, default=8, help="largest number of clusters tried (default: 8)")
    p.add_argument("--k", type=int, default=None, help="force this many clusters instead of the BIC minimum")
    p.add_argument("--seed", type=int, default=0, help="random_state of every GMM fit (default: 0)")
    p.add_argument("--covariance", default="full", choices=("full", "diag", "tied", "spherical"),
                   help="GMM covariance structure (default: full)")
    p.add_argument("--prefix", default=None,
                   help="scoop names are PREFIX1, PREFIX2, ... by weight (default: 'HAND-', e.g. ssg-1)")
    p.add_argument("--exclude", default=None, metavar="OBJECTS",
                   help="leave out the designs of these objects (a set name, comma list or YAML): held out "
                        "to evaluate the catalog on objects it never saw")
    p.set_defaults(func=cmd_cluster)


def cmd_cluster(args: argparse.Namespace) -> int:
    from scoop_gym.agents.cluster import run_cluster
    from scoop_gym.objects import resolve_objects

    _check_positive("--kmax", args.kmax)
    _check_positive("--k", args.k)
    exclude = () if args.exclude is None else [o.name for o in resolve_objects(args.exclude)]
    run = run_cluster(args.run, out=args.out, kmax=args.kmax, seed=args.seed, covariance_type=args.covariance,
                      k=args.k, prefix=args.prefix, exclude=exclude)
    res, rows = run.result, run.rows
    dup = f", {rows.n_duplicates} repeated pair(s) dropped" if rows.n_duplicates else ""
    dup += f", {rows.n_excluded} row(s) of excluded objects left out" if rows.n_excluded else ""
    print(f"{run.hand}: {res.describe_k()}; {res.n} feasible designs ({rows.n_infeasible} infeasible dropped, "
          f"{rows.n_skipped} unreadable line(s) skipped{dup})")
    print(run.table)
    for name, fields in run.clipped.items():
        print(f"note: the mean of {name} was clipped into the design bounds in {', '.join(fields)}")
    print(f"\ncatalog -> {run.files['catalog']} (use as --scoops {run.files['catalog']})")
    print(f"STLs, bic.png, clusters.png, clusters.md -> {run.out}")
    return 0


# -- train / eval (RL baselines) --------------------------------------------------------------------
def _add_train(sub) -> None:
    p = sub.add_parser("train", help="train a stable-baselines3 agent (PPO, SAC) on a scoop_gym env",
                       description="Train with the hyperparameters shipped for the env (scoop_gym/agents/rl/"
                                   "hyperparams/<env>.yml, one section per algorithm) into a run folder "
                                   "OUT/<env>_<algo>_<hand>_s<seed>_<time>: config.yml, model.zip, monitor CSVs, "
                                   "TensorBoard logs, curve.png, train.json (docs/leaderboard.md).")
    p.add_argument("--algo", required=True, help="ppo or sac")
    p.add_argument("--env", required=True, help="ScoopGrasp-v0, ScoopSelect-v0 or ScoopDesign-v0")
    p.add_argument("--hand", default="ssg", help="ssg or softhand (default: ssg)")
    p.add_argument("--steps", type=int, default=None, help="env steps (default: the YAML's n_timesteps)")
    p.add_argument("--seed", type=int, default=0, help="seed of the model and the envs (env i: seed + i)")
    p.add_argument("--out", default="runs/rl", help="parent folder of the run folder (default: runs/rl)")
    p.add_argument("--yaml", default=None, help="another hyperparameter file (same schema)")
    p.add_argument("--hyperparams", nargs="+", default=None, metavar="KEY=VALUE",
                   help="override hyperparameters (values are YAML; null deletes, e.g. env_wrapper=null)")
    p.add_argument("--env-kwargs", nargs="+", default=None, metavar="KEY=VALUE",
                   help="override env arguments (values are YAML), e.g. dataset=runs/ssg/data")
    p.add_argument("--tag", default=None, help="suffix of the run folder name (e.g. scratch)")
    p.add_argument("--no-tensorboard", action="store_true", help="write no TensorBoard logs")
    p.add_argument("--progress", action="store_true", help="show a progress bar")
    p.set_defaults(func=cmd_train)


def cmd_train(args: argparse.Namespace) -> int:
    from scoop_gym.agents.rl.config import parse_overrides
    from scoop_gym.agents.rl.train import train

    _check_positive("--steps", args.steps)
    command = " ".join([PROG, *sys.argv[1:]]) if sys.argv[1:2] == ["train"] else None
    run = train(args.env, args.algo, args.hand, args.steps, args.seed, args.out, args.yaml,
                parse_overrides(args.hyperparams), parse_overrides(args.env_kwargs), args.tag,
                tensorboard=not args.no_tensorboard, progress=args.progress, command=command)
    import json

    info = json.loads((run / "train.json").read_text(encoding="utf-8"))
    print(f"{run}: {info['env_steps']} env steps in {info['wall_seconds']:.0f} s ({info['steps_per_second']:.0f}/s), "
          f"{info['episodes']} episodes")
    print(f"evaluate: {PROG} eval {run} --episodes 100")
    return 0


def _add_eval(sub) -> None:
    p = sub.add_parser("eval", help="evaluate a trained run or a reference policy: success rate, Wilson interval",
                       description="Run EPISODES episodes with SB3's evaluate_policy on one env seeded with SEED "
                                   "(the same episodes for every policy) and write eval.json: success rate with "
                                   "its 95 % Wilson interval, returns, lengths. Either a RUN folder from "
                                   "scoop-gym train, or --baseline with --env.")
    p.add_argument("run", metavar="RUN", nargs="?", default=None, help="run folder from scoop-gym train")
    p.add_argument("--episodes", type=int, default=100, help="episodes (default: 100)")
    p.add_argument("--seed", type=int, default=100, help="seed of the evaluation env (default: 100)")
    p.add_argument("--env-kwargs", nargs="+", default=None, metavar="KEY=VALUE",
                   help="override env arguments (YAML values; null deletes), e.g. dataset=null objects=novel")
    p.add_argument("--stochastic", action="store_true", help="sample actions instead of the deterministic policy")
    p.add_argument("--out", default=None, help="JSON file (default: RUN/eval.json; required with --baseline)")
    p.add_argument("--baseline", default=None,
                   help="a reference policy instead of RUN: scripted, random (any env), cnn, best-average "
                        "(ScoopSelect-v0), ga, cmaes (ScoopDesign-v0)")
    p.add_argument("--env", default=None, help="the env of --baseline")
    p.add_argument("--hand", default="ssg", help="the hand of --baseline (default: ssg)")
    p.add_argument("--model", default=None, help="selector checkpoint for --baseline cnn and --selection-test")
    p.add_argument("--train", default=None, help="the selector's training dataset (--baseline best-average, "
                                                 "--selection-test)")
    p.add_argument("--selection-test", default=None, metavar="DATA",
                   help="ScoopSelect-v0 runs: also score the run's picks on DATA's scenes (top-1 agreement with "
                        "the oracle, regret, success) next to the CNN of --model and the baselines")
    p.set_defaults(func=cmd_eval)


def cmd_eval(args: argparse.Namespace) -> int:
    from scoop_gym.agents.rl.config import parse_overrides
    from scoop_gym.agents.rl.evaluate import evaluate_run, one_line

    _check_positive("--episodes", args.episodes)
    env_kwargs = parse_overrides(args.env_kwargs)
    if args.baseline is not None:
        from scoop_gym.agents.rl.baselines import evaluate_baseline

        if args.run is not None or args.env is None or args.out is None:
            raise ValueError("--baseline takes --env and --out, and no RUN")
        summary = evaluate_baseline(args.baseline, args.env, args.hand, args.episodes, args.seed, env_kwargs,
                                    model=args.model, train=args.train, out=args.out)
        print(one_line(summary))
        print(f"-> {args.out}")
        return 0
    if args.run is None:
        raise ValueError("give a RUN folder, or --baseline with --env")
    summary = evaluate_run(args.run, args.episodes, args.seed, env_kwargs, deterministic=not args.stochastic,
                           out=args.out)
    print(one_line(summary))
    print(f"-> {args.out or Path(args.run) / 'eval.json'}")
    if args.selection_test is not None:
        from scoop_gym.agents.rl.evaluate import selection_table

        if args.model is None or args.train is None:
            raise ValueError("--selection-test needs --model (the CNN) and --train (its training dataset)")
        out, text = selection_table(args.run, args.model, args.train, args.selection_test)
        print(text, end="")
        print(f"-> {out}")
    return 0


# -- entry point ------------------------------------------------------------------------------------
# Each subcommand registers its parser here; add new ones to this list.
SUBCOMMANDS: tuple[Callable[[Any], None], ...] = (
    _add_evaluate, _add_design, _add_cluster, _add_fidelity, _add_collect, _add_train_selector, _add_select,
    _add_evaluate_selector, _add_experiment, _add_pipeline, _add_demo, _add_export_stl, _add_bench, _add_validate,
    _add_train, _add_eval,
)


def build_parser() -> argparse.ArgumentParser:
    """The ``scoop-gym`` argument parser."""
    from scoop_gym import __version__

    parser = argparse.ArgumentParser(prog=PROG, description="Scoop grasp environments, design and evaluation "
                                                            "for soft hands with scoops.")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    if isinstance(exc, OSError) and exc.filename is not None and str(exc.filename) not in text:
        text = f"{text}: {exc.filename}"
    return text or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``scoop-gym`` with ``argv`` (default: ``sys.argv[1:]``); returns the exit status."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
