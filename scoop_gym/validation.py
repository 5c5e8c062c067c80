"""Validation studies of the simulator itself (not of designs): solver settings and memory.

``solver_agreement`` answers "are outcomes a property of the design or of the integrator?":
the same varied trial list at the chosen settings and at a 4× finer reference (time step / 4,
solver iterations × 4, same control rate), compared trial by trial.
``reset_memory`` answers "do long runs leak?": resident memory over thousands of resets that
swap scoops and objects.

``scoop-gym validate`` runs both and prints the figures quoted in docs/results.md.
"""

from __future__ import annotations

import gc
import itertools
import time

import numpy as np

from scoop_gym.sim.bullet import SolverSettings

AGREEMENT_CONDITIONS = {
    "ssg": "none,OS,1A,1B,1C",
    "softhand": "none,2A,2B,2C,2D",
}
AGREEMENT_OBJECTS = "foam_ball,wooden_ball,drink_can,tea_box,coffee_mug,plush_toy,pringles_standing"


def solver_agreement(settings: SolverSettings | None = None, factor: int = 4, trials: int = 1,
                     wall_angles=(0.4, 2.0), workers: int | None = None, progress: bool = False) -> dict:
    """Outcome agreement between ``settings`` and a ``factor``-times finer reference.

    Args:
        settings: the settings under test (default: the env's).
        factor: refinement of the reference (time step / factor, iterations × factor).
        trials: seeds per (hand, scoop, object, wall angle) condition.
        wall_angles: wall orientations, rad.
        workers: processes.
        progress: show progress bars.

    Returns:
        ``{"settings", "reference", "trials", "agreement", "successes", "reference_successes",
        "seconds", "reference_seconds", "disagreements": [...]}``; agreement is the fraction of
        trials with the same success flag, seconds the wall time of each run.
    """
    from scoop_gym.trials import run_trials

    settings = settings or SolverSettings()
    reference = settings.refined(factor)
    results, seconds = {}, {}
    for name, solver in (("settings", settings), ("reference", reference)):
        start = time.perf_counter()
        outcomes = []
        for hand, scoops in AGREEMENT_CONDITIONS.items():
            outcomes += run_trials(hand, scoops, AGREEMENT_OBJECTS, trials=trials, seed=0,
                                   wall_angles=list(wall_angles), workers=workers, progress=progress,
                                   solver=solver)
        results[name] = outcomes
        seconds[name] = time.perf_counter() - start
    pairs = list(zip(results["settings"], results["reference"], strict=True))
    same = [a.success == b.success for a, b in pairs]
    return {
        "settings": settings.__dict__, "reference": reference.__dict__, "trials": len(pairs),
        "agreement": float(np.mean(same)),
        "successes": sum(a.success for a, _ in pairs), "reference_successes": sum(b.success for _, b in pairs),
        "seconds": seconds["settings"], "reference_seconds": seconds["reference"],
        "disagreements": [{"hand": a.hand, "scoop": a.scoop, "object": a.object, "seed": a.seed,
                           "wall_angle": a.wall_angle, "success": a.success, "reference_success": b.success}
                          for a, b in pairs if a.success != b.success],
    }


def reset_memory(resets: int = 2000, hand: str = "ssg", warmup: int = 100) -> dict:
    """Resident memory of one env over ``resets`` resets that cycle scoops and objects.

    Returns:
        ``{"resets", "rss_start_mb", "rss_end_mb", "growth_percent", "samples_mb"}``; the start is
        taken after ``warmup`` resets (allocator and mesh caches warm).
    """
    import psutil

    from scoop_gym.design import CATALOGS
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    proc = psutil.Process()
    scoops = itertools.cycle([*CATALOGS[hand].values(), None])
    objects = itertools.cycle(["drink_can", "tea_box", "wooden_ball", "coffee_mug", "plush_toy"])
    env = ScoopGraspEnv(hand=hand, object="drink_can")
    samples = []
    try:
        for i in range(warmup + resets):
            env.reset(seed=i, options={"scoop": next(scoops), "object": next(objects)})
            if i == warmup - 1:
                gc.collect()
                start = proc.memory_info().rss
            if i >= warmup and (i - warmup) % max(1, resets // 10) == 0:
                samples.append(proc.memory_info().rss / 2**20)
        gc.collect()
        end = proc.memory_info().rss
    finally:
        env.close()
    return {"resets": resets, "hand": hand, "rss_start_mb": start / 2**20, "rss_end_mb": end / 2**20,
            "growth_percent": 100.0 * (end - start) / start, "samples_mb": samples}
