"""Where a MuJoCo trial's time beyond its physics goes (docs/results.md, Throughput).

    python scripts/trial_profile.py [--hand ssg] [--scoop OS] [--trials 30] [--out runs/v5/trial-profile.json]

Runs scripted trials on the ``training`` objects (seeds 0..N-1, one process, after one untimed pass over the same
seeds, so that every scene is compiled and kept as in a long run) with the env's main blocks wrapped in timers,
``mj_step`` among them, and prints each block's seconds (blocks nest: a step contains its glide, the glide its
physics), and writes them to ``--out`` for docs/results.md (``scripts/results_tables.py``). The wrappers cost a
little per call, so the total is somewhat above an unwrapped run's.
"""

from __future__ import annotations

import argparse
import collections
import sys
import time


def profile(hand: str, scoop: str, trials: int) -> tuple[float, dict[str, float]]:
    """Total seconds of ``trials`` scripted episodes and the seconds spent in each wrapped block."""
    from scoop_gym.control.scripted import ScoopGraspController
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
    from scoop_gym.rollout import run_episode
    from scoop_gym.sim import timed_physics
    from scoop_gym.sim.mujoco.soft import SoftPairs
    from scoop_gym.sim.mujoco.world import MujocoHand, MujocoWorld

    spent: dict[str, float] = collections.defaultdict(float)
    blocks = [(ScoopGraspEnv, "reset", "reset"),
              (ScoopGraspEnv, "_place_hand", "reset: hand placed (a kept scene rewritten)"),
              (MujocoWorld, "_compile", "reset: compile"), (ScoopGraspEnv, "step", "env.step"),
              (MujocoHand, "glide_wrist", "env.step: wrist glide"), (SoftPairs, "track", "glide: soft pairs' update"),
              (ScoopGraspEnv, "_evaluate", "env.step: reading and scoring"),
              (MujocoWorld, "read_contacts", "scoring: contacts"), (ScoopGraspEnv, "_state_vector", "env.step: state"),
              (ScoopGraspController, "__call__", "controller")]
    originals = [(cls, name, getattr(cls, name)) for cls, name, _ in blocks]

    def timed(fn, label):
        def call(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[label] += time.perf_counter() - t0
        return call

    for (cls, name, label), (_, _, fn) in zip(blocks, originals, strict=True):
        setattr(cls, name, timed(fn, label))
    clock = [0.0]
    try:
        with timed_physics("mujoco", clock):
            env = ScoopGraspEnv(hand=hand, scoop=scoop, object="training", engine="mujoco")
            for seed in range(trials):  # untimed: compiles and keeps each scene
                run_episode(env, ScoopGraspController(env.control_dt), seed=seed)
            spent.clear()
            clock[0] = 0.0
            start = time.perf_counter()
            for seed in range(trials):
                run_episode(env, ScoopGraspController(env.control_dt), seed=seed)
            total = time.perf_counter() - start
            env.close()
    finally:
        for cls, name, fn in originals:
            setattr(cls, name, fn)
    spent["mj_step"] = clock[0]
    return total, dict(spent)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hand", default="ssg")
    parser.add_argument("--scoop", default="OS")
    parser.add_argument("--trials", type=int, default=30)
    parser.add_argument("--out", help="also write the blocks' seconds here (JSON)")
    args = parser.parse_args(argv)
    if args.trials < 1:
        parser.error("--trials must be >= 1")
    total, spent = profile(args.hand, args.scoop, args.trials)
    print(f"{args.trials} {args.hand} trials with {args.scoop} on the training objects (MuJoCo): {total:.3f} s")
    for label, seconds in sorted(spent.items(), key=lambda kv: -kv[1]):
        print(f"    {label:34s} {seconds:7.3f} s")
    if args.out:
        from scoop_gym import provenance
        from scoop_gym.atomic import atomic_write_json
        from scoop_gym.bench import machine_info

        atomic_write_json(args.out, {"hand": args.hand, "scoop": args.scoop, "trials": args.trials,
                                     "total_seconds": total, "blocks": spent, "machine": machine_info(),
                                     "stamp": provenance.result_stamp("mujoco")})
    return 0


if __name__ == "__main__":
    sys.exit(main())
