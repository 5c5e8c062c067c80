"""``scoop-gym train`` and ``eval``: stable-baselines3 agents on the scoop_gym envs, and their evaluation beside
reference policies (:mod:`scoop_gym.agents.rl`)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from scoop_gym.cli.common import PROG, check_positive
from scoop_gym.sim import ENGINES


def add_commands(sub) -> None:
    _add_train(sub)
    _add_eval(sub)


def _add_train(sub) -> None:
    p = sub.add_parser("train", help="train a stable-baselines3 agent (PPO, SAC) on a scoop_gym env",
                       description="Train with the hyperparameters shipped for the env (scoop_gym/agents/rl/"
                                   "hyperparams/<env>.yml, one section per algorithm) into a run folder "
                                   "OUT/<env>_<algo>_<hand>_s<seed>_<time>: config.yml, model.zip, monitor CSVs, "
                                   "TensorBoard logs, curve.png, train.json (docs/leaderboard.md).")
    p.add_argument("--algo", required=True, help="ppo, sac or dqn (dqn: discrete actions, ScoopSelect-v0)")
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
    p.add_argument("--engine", default=None, choices=ENGINES,
                   help="physics engine of the env (the same as --env-kwargs engine=...; default: the env's, "
                        "pybullet, or the run's own for a RUN)")
    p.add_argument("--tag", default=None, help="suffix of the run folder name (e.g. scratch)")
    p.add_argument("--no-tensorboard", action="store_true", help="write no TensorBoard logs")
    p.add_argument("--progress", action="store_true", help="show a progress bar")
    p.set_defaults(func=cmd_train)


def cmd_train(args: argparse.Namespace) -> int:
    import json

    from scoop_gym.agents.rl.config import parse_overrides
    from scoop_gym.agents.rl.train import train

    check_positive("--steps", args.steps)
    # The command line goes into the run's config when it is this process's own (not a call of main([...])).
    command = " ".join([PROG, *sys.argv[1:]]) if sys.argv[1:2] == ["train"] else None
    run = train(args.env, args.algo, args.hand, args.steps, args.seed, args.out, args.yaml,
                parse_overrides(args.hyperparams), _with_engine(parse_overrides(args.env_kwargs), args.engine),
                args.tag,
                tensorboard=not args.no_tensorboard, progress=args.progress, command=command)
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
    p.add_argument("--engine", default=None, choices=ENGINES,
                   help="physics engine of the env (the same as --env-kwargs engine=...; default: the env's, "
                        "pybullet, or the run's own for a RUN)")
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

    check_positive("--episodes", args.episodes)
    env_kwargs = _with_engine(parse_overrides(args.env_kwargs), args.engine)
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


def _with_engine(env_kwargs: dict | None, engine: str | None) -> dict | None:
    """``--env-kwargs`` with ``--engine`` in it (the two must not disagree)."""
    if engine is None:
        return env_kwargs
    env_kwargs = dict(env_kwargs or {})
    if env_kwargs.get("engine", engine) != engine:
        raise ValueError(f"--engine {engine} and --env-kwargs engine={env_kwargs['engine']} disagree")
    env_kwargs["engine"] = engine
    return env_kwargs
