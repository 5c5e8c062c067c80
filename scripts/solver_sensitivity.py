"""How sensitive are trial outcomes to a meaningless change of the solver? (docs/results.md, solver settings)

    python scripts/solver_sensitivity.py --workers 2 --out runs/solver-sensitivity.json
    python scripts/solver_sensitivity.py --workers 2 --solver-v1     # around version 1's solver settings

Runs the solver study's 140 trials (``scoop_gym.validation.study_outcomes``: both hands' catalogs and no
scoop × 7 training objects × 2 wall angles) at the env's settings (360 Hz, 50 iterations, since physics
version 2), with one iteration more and one fewer, then at the 4× finer step with 50 and 51, and
prints the trial-by-trial agreement of the pairs. One iteration more or less has no physical meaning:
the agreement of such a pair is the noise floor that any comparison of settings sits on. ``--pgs`` adds
the settings and their reference with PyBullet's MLCP solver (PGS) instead of sequential impulse. About
8 minutes on 2 workers at version 2 (10 with ``--pgs``), 7 at version 1. ``--solver-v1`` studies version 1's
solver settings (240 Hz, friction cone) with today's hands.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time

from scoop_gym.sim.settings import PHYSICS_V1, SolverSettings
from scoop_gym.validation import study_outcomes


def _name(settings: SolverSettings, suffix: str = "") -> str:
    return f"{round(1.0 / settings.time_step)} Hz, {settings.solver_iterations}{suffix}"


def study(base: SolverSettings) -> tuple[dict[str, SolverSettings], list[tuple[str, str]]]:
    """The runs (name -> settings) and the compared pairs of the study around ``base``."""
    n = base.solver_iterations
    more, fewer = (dataclasses.replace(base, solver_iterations=n + k) for k in (1, -1))
    ref, ref_more = base.refined(4), more.refined(4)
    runs = {_name(s): s for s in (base, more, fewer, ref, ref_more)}
    b, m, f, r, rm = runs
    return runs, [(b, r), (b, m), (b, f), (m, f), (r, rm), (m, rm)]


def pgs_study(base: SolverSettings) -> tuple[dict[str, SolverSettings], list[tuple[str, str]]]:
    """The MLCP-PGS runs (the settings and their 4x finer reference) and their pairs."""
    runs = {_name(base, ", PGS"): base, _name(base.refined(4), ", PGS"): base.refined(4)}
    b, r = runs
    return runs, [(b, r), (b, _name(base.refined(4)))]


def _use_pgs() -> None:
    """Every world built from here on (the pool's workers are forked from this process) solves with MLCP + PGS."""
    from scoop_gym.sim.bullet import BulletWorld
    from scoop_gym.sim.bullet.client import pybullet

    reset_world = BulletWorld.reset_world

    def reset_with_pgs(self):
        reset_world(self)
        self.client.setPhysicsEngineParameter(constraintSolverType=pybullet.CONSTRAINT_SOLVER_LCP_PGS)

    BulletWorld.reset_world = reset_with_pgs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default=None, help="also write the outcomes and agreements (JSON)")
    parser.add_argument("--pgs", action="store_true", help="also run PyBullet's MLCP solver (PGS), last")
    parser.add_argument("--solver-v1", action="store_true",
                        help="study version 1's solver settings (240 Hz, friction cone) instead of the env's")
    args = parser.parse_args(argv)
    base = PHYSICS_V1 if args.solver_v1 else SolverSettings()
    success: dict[str, list[bool]] = {}
    runs, pairs = study(base)
    pgs_runs: dict[str, SolverSettings] = {}
    if args.pgs:
        pgs_runs, pgs_pairs = pgs_study(base)
        runs.update(pgs_runs)
        pairs += pgs_pairs
    for name, solver in runs.items():
        if name in pgs_runs and not any(n in pgs_runs for n in success):
            _use_pgs()  # after every sequential-impulse run
        start = time.perf_counter()
        outcomes = study_outcomes(solver, workers=args.workers)
        success[name] = [o.success for o in outcomes]
        print(f"{name}: {sum(success[name])} of {len(outcomes)} succeed ({time.perf_counter() - start:.0f} s)")
    rows = []
    for a, b in pairs:
        same = sum(x == y for x, y in zip(success[a], success[b], strict=True)) / len(success[a])
        rows.append({"a": a, "b": b, "agreement": same, "successes": [sum(success[a]), sum(success[b])]})
        print(f"{a} vs {b}: agreement {100 * same:.1f} % ({sum(success[a])} vs {sum(success[b])} successes)")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            json.dump({"success": success, "pairs": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
