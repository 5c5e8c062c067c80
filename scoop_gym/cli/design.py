"""``scoop-gym design``, ``cluster`` and ``fidelity``: designed scoops per object–wall pair, the catalog they
cluster into, and how well the design objective predicts dynamic success."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from scoop_gym.cli.common import add_backend_args, add_engine_arg, check_positives
from scoop_gym.grasp.quality import DEFAULT_QUALITY
from scoop_gym.runlock import exclusive_run


def add_commands(sub) -> None:
    _add_design(sub)
    _add_cluster(sub)
    _add_fidelity(sub)


def _add_design(sub) -> None:
    from scoop_gym.agents.design.methods import DEFAULT_METHODS, METHODS

    defaults = ", ".join(f"{hand} {name}" for hand, name in DEFAULT_METHODS.items())
    p = sub.add_parser("design", help="optimize a scoop per object-wall pair",
                       description="For every object of OBJECTS and ORIENTATIONS random wall directions, "
                                   "optimize the design x = [dx, dy, l, w, gamma_s, gamma_h] with a design "
                                   "method (--method; the options below override its settings) and append one "
                                   "JSON row per pair to OUT/designs.jsonl. Re-running the same command "
                                   "resumes; OUT/run.json keeps the settings.")
    p.add_argument("--hand", required=True, help="ssg or softhand")
    p.add_argument("--method", default=None,
                   help=f"{', '.join(METHODS)}: ga (the genetic algorithm on the quasi-static objective), "
                        "rollout-search (random search, 24 designs x 2 scripted MuJoCo trials per pair), "
                        "ga-rerank (the GA's 5 best candidates re-ranked by 3 trials each) "
                        f"(default: the leaderboard's verdict per hand, {defaults})")
    p.add_argument("--objects", default="design",
                   help="built-in set name, object names as a comma list, or a YAML path (default: design)")
    p.add_argument("--exclude", default=None, metavar="OBJECTS",
                   help="leave these objects out (a set name, comma list or YAML): held out for evaluation")
    p.add_argument("--orientations", type=int, default=6, help="wall directions per object (default: 6)")
    p.add_argument("--seed", type=int, default=0, help="seed of the wall directions and optimizers (default: 0)")
    p.add_argument("--optimizer", default=None, help="ga, random or cmaes (default: the method's)")
    p.add_argument("--objective", default=None,
                   help="gii (quasi-static: quality + 1/(1 + misalignment)) or rollout (success rate of "
                        "scripted dynamic trials) (default: the method's)")
    p.add_argument("--quality", default=DEFAULT_QUALITY,
                   help="quasi-static index: gii, min_singular_value, ferrari_canny or force_margin (push-only "
                        "forces against the weight and lift within the hand's drive limits) "
                        f"(default: {DEFAULT_QUALITY})")
    p.add_argument("--population", type=int, default=None,
                   help="GA population / random-search batch (default: the method's; 100 for the GA)")
    p.add_argument("--budget", type=int, default=None,
                   help="objective evaluations for random search and CMA-ES (default: the method's; 1600 "
                        "outside rollout-search)")
    p.add_argument("--budget-match", default=None, metavar="GA_RUN",
                   help="random/cmaes: give each pair the evaluations the GA run in GA_RUN spent on it")
    p.add_argument("--stall-generations", type=int, default=None,
                   help="GA: stop when the best gained < --tolerance over this many generations (default: 3)")
    p.add_argument("--tolerance", type=float, default=None, help="GA stall tolerance (default: 0.001)")
    p.add_argument("--rollout-trials", type=int, default=None,
                   help="trials per design with --objective rollout (default: the method's; 3 outside "
                        "rollout-search)")
    p.add_argument("--rollout-engine", default=None,
                   help="the engine of --objective rollout's trials: mujoco or pybullet (default: mujoco)")
    p.add_argument("--rerank", type=int, default=None, metavar="K",
                   help="re-rank the optimizer's K best distinct feasible candidates by scripted trials and keep "
                        "the one that grasps most often (quasi-static objective only; default: the method's)")
    p.add_argument("--rerank-trials", type=int, default=None,
                   help="trials per candidate with --rerank (default: the method's, 3)")
    p.add_argument("--rerank-engine", default=None,
                   help="the engine of --rerank's trials: mujoco or pybullet (default: mujoco)")
    p.add_argument("--limit", type=int, default=None, help="design only the first N pairs")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    add_backend_args(p)
    p.add_argument("--out", required=True, help="run folder")
    p.set_defaults(func=cmd_design)


def cmd_design(args: argparse.Namespace) -> int:
    import statistics

    from scoop_gym.agents.design.methods import check_method, default_method, method_settings
    from scoop_gym.agents.design.runner import run_design
    from scoop_gym.design import check_hand
    from scoop_gym.objects import resolve_objects
    from scoop_gym.trials import default_workers

    hand = check_hand(args.hand)
    method = default_method(hand) if args.method is None else check_method(args.method)
    check_positives(args, "--orientations", "--population", "--budget", "--rollout-trials", "--workers", "--limit",
                    "--stall-generations", "--rerank-trials")
    settings = method_settings(hand, method, optimizer=args.optimizer, objective=args.objective,
                               quality=args.quality, seed=args.seed, orientations=args.orientations,
                               budget=args.budget, population=args.population, rollout_trials=args.rollout_trials,
                               rollout_engine=args.rollout_engine, budget_match=args.budget_match,
                               stall_generations=args.stall_generations, tolerance=args.tolerance,
                               rerank=args.rerank, rerank_trials=args.rerank_trials,
                               rerank_engine=args.rerank_engine)
    objects = resolve_objects(args.objects)
    if args.exclude is not None:
        excluded = {o.name for o in resolve_objects(args.exclude)}
        objects = [o for o in objects if o.name not in excluded]
        if not objects:
            raise ValueError(f"--exclude {args.exclude!r} leaves no object of {args.objects!r}")
    print(f"design method {method} on {hand}: {settings.optimizer} on the {settings.objective} objective")
    with exclusive_run(args.out):  # one writer per run folder: two would append every pair twice
        rows = run_design(settings, objects, args.out, workers=args.workers or default_workers(), progress=True,
                          limit=args.limit, backend=args.backend, address=args.address)
    feasible = [r for r in rows if r["feasible"]]
    if settings.objective == "rollout":  # every design is tried, so every row is "feasible"
        print(f"{len(rows)} pairs -> {Path(args.out) / 'designs.jsonl'}")
    else:
        print(f"{len(rows)} pairs -> {Path(args.out) / 'designs.jsonl'}; {len(feasible)} feasible")
    if rows:
        def median(key: str) -> float:
            return statistics.median(r[key] for r in rows)

        if settings.objective == "rollout":
            print(f"median success of the chosen design in its {settings.rollout_trials} design-time trials "
                  f"{median('objective'):.2f}, median {median('evaluations'):g} designs tried, "
                  f"median {median('seconds'):.2f} s per pair")
        else:
            print(f"median objective {median('objective'):.3f}, median GII {median('gii'):.3f}, "
                  f"median generations {median('generations'):g}, median {median('seconds'):.2f} s per pair")
        reranked = [r for r in rows if "rerank_pick" in r]
        if reranked:
            print(f"re-ranked by trials on {len(reranked)} pairs: another candidate than the optimizer's best won on "
                  f"{sum(r['rerank_pick'] > 0 for r in reranked)}, median "
                  f"{statistics.median(r['rerank_trials_run'] for r in reranked):g} trials per pair")
    return 0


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

    check_positives(args, "--kmax", "--k")
    exclude = () if args.exclude is None else [o.name for o in resolve_objects(args.exclude)]
    with _lock_beside_run(args.run, args.out or Path(args.run) / "catalog"):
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


def _add_fidelity(sub) -> None:
    p = sub.add_parser("fidelity", help="measure how well the quasi-static objective predicts dynamic success",
                       description="For PAIRS pairs of a design run, score the run's design, every catalog "
                                   "scoop and RANDOM random designs quasi-statically and by TRIALS dynamic "
                                   "trials; write rank correlations to OUT/fidelity.{json,md,png}, on all pairs "
                                   "and on a selection and a held-out half (split by object). Resumes.")
    p.add_argument("run", metavar="RUN", help="design run folder holding designs.jsonl")
    p.add_argument("--pairs", type=int, default=50, help="pairs sampled evenly from the run (default: 50)")
    p.add_argument("--random", type=int, default=2, help="random designs per pair (default: 2)")
    p.add_argument("--trials", type=int, default=5, help="dynamic trials per combination (default: 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of trial 0 and the random designs (default: 0)")
    p.add_argument("--objects", default="design", help="where the run's objects are found (default: design)")
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--quality", default=None,
                   help="index of the objective scored: gii, min_singular_value, ferrari_canny or force_margin "
                        "(default: the run's own)")
    add_engine_arg(p, "the dynamic trials")
    p.add_argument("--out", default=None, help="output folder (default: RUN/fidelity, RUN/fidelity-mujoco with "
                                               "--engine mujoco)")
    p.set_defaults(func=cmd_fidelity)


def cmd_fidelity(args: argparse.Namespace) -> int:
    from scoop_gym.agents.design.fidelity import report, run_fidelity
    from scoop_gym.trials import default_workers

    check_positives(args, "--pairs", "--trials", "--workers")
    if args.random < 0:
        raise ValueError(f"--random must be >= 0, got {args.random}")
    out = args.out or _fidelity_out(args)
    with _lock_beside_run(args.run, out or Path(args.run) / "fidelity"):  # run_fidelity's default folder
        summary = run_fidelity(args.run, pairs=args.pairs, random_designs=args.random, trials=args.trials,
                               seed=args.seed, workers=args.workers or default_workers(), progress=True,
                               out=out, objects=args.objects, quality=args.quality, engine=args.engine)
    print(report(summary))
    return 0


def _lock_beside_run(run: str, out: str | Path):
    """:func:`exclusive_run` on the output folder ``out`` of a command that reads the design run ``run``.

    No lock (and so no folder created) when ``run`` is not a folder: the command's own "not found" error says
    more than a lock would.
    """
    return exclusive_run(out) if Path(run).is_dir() else contextlib.nullcontext()


def _fidelity_out(args: argparse.Namespace) -> str | None:
    """The default output folder of ``fidelity``: RUN/fidelity, or RUN/fidelity-ENGINE off PyBullet."""
    from pathlib import Path

    return None if args.engine == "pybullet" else str(Path(args.run) / f"fidelity-{args.engine}")
