"""The ``scoop-gym`` command line: one console script, one subcommand per task, one module per command group.

Subcommands (``scoop-gym <command> --help`` lists each one's options), by module:

* :mod:`~scoop_gym.cli.evaluate` — ``evaluate``: scripted scoop grasp trials per (scoop, object), success
  rates to JSON.
* :mod:`~scoop_gym.cli.design` — ``design``: a designed scoop per object–wall pair (GA on GII), resumable;
  ``cluster``: GMM + BIC over a design run's feasible designs, the scoop catalog with STLs and figures;
  ``fidelity``: rank correlation of the quasi-static objective with dynamic success.
* :mod:`~scoop_gym.cli.selector` — ``collect``: voxel grids of random scenes labelled with every scoop's
  success rate; ``train-selector``: the VoxNet-style CNN; ``select``: its scoop per object;
  ``evaluate-selector``: its picks on new scenes against random, best-on-average, nearest-neighbour, oracle.
* :mod:`~scoop_gym.cli.experiments` — ``experiment 1|2|3``: the method's experiments on novel objects;
  ``pipeline``: the whole chain, design to selection on novel objects (``--quick``: a few minutes).
* :mod:`~scoop_gym.cli.demo` — ``demo``: one rendered trial, PNG frames and an animated GIF.
* :mod:`~scoop_gym.cli.export` — ``export-stl``: a print-ready STL of a catalog scoop.
* :mod:`~scoop_gym.cli.bench` — ``bench``: throughput figures for this machine (SPEC §6).
* :mod:`~scoop_gym.cli.validate` — ``validate``: outcome agreement with a finer physics step and between the
  engines, memory over resets, determinism, and the sensitivity study of the stated parameters.
* :mod:`~scoop_gym.cli.rl` — ``train``: a stable-baselines3 agent (PPO, SAC) into a run folder; ``eval``: a
  run or a reference policy on fresh episodes, success with a Wilson interval.
* :mod:`~scoop_gym.cli.leaderboard` — ``leaderboard``: the learning benchmark's manifest (three tracks, both hands,
  seeds), resumably, into results, learning curves and a rendered page.

Each module parses its own arguments and calls the library; this one only dispatches. Bad names and values
exit with status 2 and one line ``scoop-gym: error: ...`` on stderr; so does a command whose run folder or
output another command is writing (:mod:`scoop_gym.runlock`: a run has one writer).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from scoop_gym.cli import bench, demo, design, evaluate, experiments, export, leaderboard, rl, selector, validate
from scoop_gym.cli.common import EXIT_USAGE, PROG
from scoop_gym.runlock import RunLockedError

COMMAND_GROUPS = (evaluate, design, selector, experiments, demo, export, bench, validate, rl, leaderboard)
"""The modules whose ``add_commands(subparsers)`` register the subcommands, in ``--help`` order."""


class _Version(argparse.Action):
    """``--version``: the release, the physics version and the installed dependency set (computed only if asked)."""

    def __call__(self, parser, namespace, values, option_string=None):
        from scoop_gym import __version__, provenance

        status, stamp = provenance.describe(), provenance.result_stamp()
        lock = {True: "the lock's", False: f"not the lock ({status['lock']})", None: "no lock file here"}
        print(f"{PROG} {__version__} (physics version {stamp['physics_version']}; dependency set "
              f"{status['dependencies']}, {lock[status['locked']]})")
        parser.exit()


def build_parser() -> argparse.ArgumentParser:
    """The ``scoop-gym`` argument parser."""
    parser = argparse.ArgumentParser(prog=PROG, description="Scoop grasp environments, design and evaluation "
                                                            "for soft hands with scoops.")
    # SUPPRESS: --version leaves no attribute behind in the namespace of a command.
    parser.add_argument("--version", action=_Version, nargs=0, default=argparse.SUPPRESS,
                        help="show the release, physics version and dependency set, and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for group in COMMAND_GROUPS:
        group.add_commands(sub)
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
    except (ValueError, OSError, RunLockedError) as exc:
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130
