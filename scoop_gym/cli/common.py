"""What several subcommands share: the program name, argument checks, and the backend and physics flags."""

from __future__ import annotations

import argparse
import math

PROG = "scoop-gym"
EXIT_USAGE = 2  # argparse's status for bad arguments; used for every bad name or value


def check_positive(name: str, value: int | None) -> None:
    """Refuse a count below 1 (``name`` is the flag, for the message)."""
    if value is not None and value < 1:
        raise ValueError(f"{name} must be >= 1, got {value}")


def check_positives(args: argparse.Namespace, *flags: str) -> None:
    """:func:`check_positive` for each of ``flags`` (``"--batch-size"`` reads ``args.batch_size``)."""
    for flag in flags:
        check_positive(flag, getattr(args, flag[2:].replace("-", "_")))


def check_gap(gap: float | None) -> float | None:
    if gap is not None and not (math.isfinite(gap) and gap >= 0.0):
        raise ValueError(f"--gap: the object-to-wall distance must be a finite number of m >= 0, got {gap}")
    return gap


def add_backend_args(p: argparse.ArgumentParser) -> None:
    """``--backend`` and ``--address``: where long runs' tasks execute (scoop_gym.parallel)."""
    from scoop_gym.parallel import BACKENDS

    p.add_argument("--backend", default="process", choices=BACKENDS,
                   help="process (a local pool) or ray (Ray tasks; needs the ray extra) (default: process)")
    p.add_argument("--address", default=None,
                   help="with --backend ray: the cluster to join ('auto', 'ray://HOST:10001'); default: start "
                        "a local Ray instance with --workers CPUs")


def add_engine_arg(p: argparse.ArgumentParser, what: str, default: str | None = "") -> None:
    """``--engine``: the physics engine of ``what`` (scoop_gym.sim.ENGINES; PyBullet by default, or ``default``;
    None leaves it to the command)."""
    from scoop_gym.sim import DEFAULT_ENGINE, ENGINES

    default = DEFAULT_ENGINE if default == "" else default
    shown = f" (default: {default})" if default else ""
    p.add_argument("--engine", default=default, choices=ENGINES,
                   help=f"physics engine of {what}: pybullet (the design card's) or mujoco (the mujoco extra: "
                        f"pip install 'scoop_gym[mujoco]'){shown}")


def add_solver_args(p: argparse.ArgumentParser, what: str) -> None:
    """``--hz``, ``--iterations`` and ``--cone-friction``: the physics settings of ``what`` (default: the env's,
    physics version 2: 360 Hz, 50 iterations, friction pyramid)."""
    p.add_argument("--hz", type=int, default=None, help=f"physics rate of {what}, Hz; a multiple of the 40 Hz "
                                                         "control rate (default: the env's, 360)")
    p.add_argument("--iterations", type=int, default=None,
                   help=f"solver iterations per physics step of {what} (default: the env's, 50)")
    p.add_argument("--cone-friction", action="store_true",
                   help="PyBullet's friction cone instead of the env's friction pyramid "
                        "(with --hz 240: physics version 1, behind the figures measured before version 2)")


def solver_from_args(args: argparse.Namespace):
    """The ``SolverSettings`` of ``--hz``, ``--iterations`` and ``--cone-friction``."""
    from scoop_gym.sim.settings import SolverSettings

    return SolverSettings.from_rate(args.hz, args.iterations, args.cone_friction)


def parse_wall_angles(text: str | None) -> list[float] | None:
    """Wall angles from text, as ``scoop-gym evaluate --wall-angles`` takes them (``run_trials``'s ``wall_angles``).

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
        raise ValueError(f"wall angles: expected an integer count or a comma list of radians, got {text!r}")
    if len(tokens) == 1 and tokens[0].lstrip("+").isdigit():
        k = int(tokens[0])
        if k < 1:
            raise ValueError(f"wall angles: the number of angles must be >= 1, got {k}")
        return [2.0 * math.pi * i / k for i in range(k)]
    angles = []
    for tok in tokens:
        try:
            a = float(tok)
        except ValueError:
            raise ValueError(f"wall angles: {tok!r} is not a number (radians)") from None
        if not math.isfinite(a):
            raise ValueError(f"wall angles: angles must be finite, got {tok!r}")
        angles.append(a)
    return angles
