"""How sensitive are trial outcomes to a meaningless change of the solver? (docs/results.md, solver settings)

    python scripts/solver_sensitivity.py --workers 2 --out runs/solver-sensitivity.json

Runs the solver study's 140 trials (``scoop_gym.validation.AGREEMENT_CONDITIONS`` × ``AGREEMENT_OBJECTS`` ×
2 wall angles) at 240 Hz with 49, 50 and 51 solver iterations, at 480 Hz with 50, and at 960 Hz with 50
and 51, then prints the trial-by-trial agreement of the pairs. One iteration more or less has no
physical meaning: the agreement of such a pair is the noise floor that any comparison of settings sits
on. ``--pgs`` adds 240 and 960 Hz with PyBullet's MLCP solver (PGS) instead of sequential impulse.
About 7 minutes on 2 workers (9 with ``--pgs``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time

from scoop_gym.sim.bullet import SolverSettings
from scoop_gym.trials import run_trials
from scoop_gym.validation import AGREEMENT_CONDITIONS, AGREEMENT_OBJECTS

RUNS = {
    "240 Hz, 50": SolverSettings(),
    "240 Hz, 51": SolverSettings(solver_iterations=51),
    "240 Hz, 49": SolverSettings(solver_iterations=49),
    "480 Hz, 50": SolverSettings().refined(2),
    "960 Hz, 50": SolverSettings().refined(4),
    "960 Hz, 51": SolverSettings(solver_iterations=51).refined(4),
}
PAIRS = [("240 Hz, 50", "960 Hz, 50"), ("240 Hz, 50", "240 Hz, 51"), ("240 Hz, 50", "240 Hz, 49"),
         ("240 Hz, 51", "240 Hz, 49"), ("960 Hz, 50", "960 Hz, 51"), ("240 Hz, 51", "960 Hz, 51"),
         ("480 Hz, 50", "960 Hz, 50"), ("480 Hz, 50", "960 Hz, 51")]
PGS_RUNS = {"240 Hz, 50, PGS": SolverSettings(), "960 Hz, 50, PGS": SolverSettings().refined(4)}
PGS_PAIRS = [("240 Hz, 50, PGS", "960 Hz, 50, PGS"), ("240 Hz, 50, PGS", "960 Hz, 50")]


def _use_pgs() -> None:
    """Every world built from here on (the pool's workers are forked from this process) solves with MLCP + PGS."""
    import pybullet

    from scoop_gym.sim.bullet import Sim

    reset_world = Sim.reset_world

    def reset_with_pgs(self):
        reset_world(self)
        self.client.setPhysicsEngineParameter(constraintSolverType=pybullet.CONSTRAINT_SOLVER_LCP_PGS)

    Sim.reset_world = reset_with_pgs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--out", default=None, help="also write the outcomes and agreements (JSON)")
    parser.add_argument("--pgs", action="store_true", help="also run PyBullet's MLCP solver (PGS), last")
    args = parser.parse_args(argv)
    success: dict[str, list[bool]] = {}
    runs, pairs = dict(RUNS), list(PAIRS)
    if args.pgs:
        runs.update(PGS_RUNS)
        pairs += PGS_PAIRS
    for name, solver in runs.items():
        if name in PGS_RUNS and not any(n in PGS_RUNS for n in success):
            _use_pgs()  # after every sequential-impulse run
        start = time.perf_counter()
        outcomes = []
        for hand, scoops in AGREEMENT_CONDITIONS.items():
            outcomes += run_trials(hand, scoops, AGREEMENT_OBJECTS, trials=1, seed=0, wall_angles=[0.4, 2.0],
                                   workers=args.workers, solver=solver)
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
