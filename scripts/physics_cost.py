"""Where a trial's time goes, and what the physics levers buy (docs/results.md, throughput).

    python scripts/physics_cost.py --trials 10 [--out FILE.json]

Runs scripted SSG trials (`OS`, cracker box, seeds 0..N-1, one process) under each variant and times
every ``stepSimulation`` inside ``env.step``:

* the physics share of ``env.step`` at the default settings;
* 50 (default), 20, 5 and 1 solver iterations;
* PyBullet's ``solverResidualThreshold`` at 1e-6, 1e-5, 1e-4 and 1e-3;
* the pads' rolling and spinning friction switched off;
* table, wall and object as maximal-coordinate rigid bodies (both hands);
* PyBullet's friction cone, as in physics version 1, instead of the pyramid (both hands);
* the MLCP solver with PGS and with Dantzig instead of sequential impulse.

The variants patch the scene for this run only; none is what the env does. Prints µs per physics step
and successes per variant. About a minute.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable

from scoop_gym.control.scripted import ScoopGraspController
from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
from scoop_gym.rollout import run_episode
from scoop_gym.sim.bullet.client import pybullet
from scoop_gym.sim.settings import SolverSettings


def _engine(**params) -> Callable[[ScoopGraspEnv], None]:
    def apply(env: ScoopGraspEnv) -> None:
        env.world.client.setPhysicsEngineParameter(**params)
    return apply


def _no_pad_friction(env: ScoopGraspEnv) -> None:
    pb = env.world.client
    for link in range(-1, pb.getNumJoints(env.hand.id)):
        pb.changeDynamics(env.hand.id, link, spinningFriction=0.0, rollingFriction=0.0)


def measure(hand: str, scoop: str, trials: int, iterations: int = 50, after_reset=None,
            maximal: bool = False) -> dict:
    """Scripted trials on the cracker box; physics µs per step, share of env.step time, successes."""
    original = pybullet.createMultiBody
    if maximal:  # bodies without links (table, wall, object) as rigid bodies; the hand stays a multibody
        def create(*args, **kwargs):
            if not kwargs.get("linkMasses"):
                kwargs["useMaximalCoordinates"] = True
            return original(*args, **kwargs)
        pybullet.createMultiBody = create
    try:
        env = ScoopGraspEnv(hand=hand, scoop=scoop, object="cracker_box",
                            solver=SolverSettings(solver_iterations=iterations))
        physics = stepping = 0.0
        steps = successes = 0
        for seed in range(trials):
            start = env.reset(seed=seed)
            if after_reset is not None:
                after_reset(env)
            raw, spent = env._step_simulation, [0.0]

            def timed_step(raw=raw, spent=spent):
                t0 = time.perf_counter()
                raw()
                spent[0] += time.perf_counter() - t0

            env._step_simulation = timed_step
            trial = run_episode(env, ScoopGraspController(env.control_dt), start=start)
            stepping += trial.step_seconds  # env.step alone, the controller not counted
            steps += trial.steps
            physics += spent[0]
            successes += trial.success
        env.close()
    finally:
        pybullet.createMultiBody = original
    substeps = SolverSettings().substeps
    return {"us_per_physics_step": 1e6 * physics / (steps * substeps), "physics_share": physics / stepping,
            "ms_per_env_step": 1e3 * stepping / steps, "successes": successes, "trials": trials}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10, help="trials per variant (default: 10)")
    parser.add_argument("--out", default=None, help="also write the rows to this JSON file")
    args = parser.parse_args(argv)
    n = args.trials
    variants: list[tuple[str, str, str, dict]] = [
        (f"{it} iterations", "ssg", "OS", {"iterations": it}) for it in (50, 20, 5, 1)]
    variants += [(f"solverResidualThreshold {t:g}", "ssg", "OS", {"after_reset": _engine(solverResidualThreshold=t)})
                 for t in (1e-6, 1e-5, 1e-4, 1e-3)]
    variants += [("pads without rolling/spinning friction", "ssg", "OS", {"after_reset": _no_pad_friction})]
    for hand, scoop in (("ssg", "OS"), ("softhand", "2B")):
        variants += [(f"{hand} multibody scene (default)", hand, scoop, {}),
                     (f"{hand} maximal-coordinate scene", hand, scoop, {"maximal": True}),
                     (f"{hand} friction cone (version 1's)", hand, scoop,
                      {"after_reset": _engine(enableConeFriction=1)})]
    variants += [(f"MLCP {name}", "ssg", "OS", {"after_reset": _engine(constraintSolverType=kind)})
                 for name, kind in (("PGS", pybullet.CONSTRAINT_SOLVER_LCP_PGS),
                                    ("Dantzig", pybullet.CONSTRAINT_SOLVER_LCP_DANTZIG))]
    rows = []
    for label, hand, scoop, kwargs in variants:
        r = measure(hand, scoop, n, **kwargs)
        rows.append({"variant": label, "hand": hand, "scoop": scoop, **r})
        print(f"{label:42s} {r['us_per_physics_step']:6.0f} us/physics step, physics {100 * r['physics_share']:3.0f} % "
              f"of env.step ({r['ms_per_env_step']:.2f} ms), successes {r['successes']}/{r['trials']}", flush=True)
    if args.out:
        from scoop_gym.atomic import atomic_write_json
        from scoop_gym.bench import machine_info

        atomic_write_json(args.out, {"machine": machine_info(), "trials": n, "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
