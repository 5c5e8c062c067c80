"""The F/T reading while the reference grasp carries an object, on both engines (docs/modelling.md, Wrist).

    python scripts/wrist_reading.py

Each hand with a Table I scoop carries the tea box (no randomization, wall angle 0, seed 0); printed: the mean
wrench over the control steps with the box 5 cm up and off the table (force N, torque N·m about {H}, world axes)
and the box's weight. `tests/test_wrist_reading.py` checks the same readings (weight within 10 %, torques alike).
"""

from __future__ import annotations

import sys

import numpy as np

from scoop_gym.control.scripted import ScoopGraspController
from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
from scoop_gym.sim import ENGINES

CASES = (("softhand", "2C", "tea_box"), ("ssg", "OS", "tea_box"))


def carried_wrench(engine: str, hand: str, scoop: str, obj: str) -> tuple[np.ndarray, float, int]:
    """Mean F/T wrench while the object is carried clear, its weight (N), and how many control steps that was."""
    env = ScoopGraspEnv(hand=hand, scoop=scoop, object=obj, wall_angle=0.0, randomize=False, engine=engine)
    try:
        obs, _ = env.reset(seed=0)
        controller = ScoopGraspController(env.control_dt)
        start_z = env.world.object_pose()[0][2]
        wrenches = []
        while True:
            obs, _, terminated, truncated, info = env.step(controller(obs))
            carried = env.world.object_pose()[0][2] - start_z > 0.05 and info["contact_forces"]["object_table"] == 0
            if info["phase"] == "lift" and carried:
                wrenches.append(env._contacts.wrench.copy())
            if terminated or truncated:
                break
        mean = np.mean(wrenches, axis=0) if wrenches else np.full(6, np.nan)
        return mean, env.layout.object_mass * 9.81, len(wrenches)
    finally:
        env.close()


def main() -> int:
    print("engine   hand     scoop object    steps  F (N)                      tau (N·m)                  weight N")
    for hand, scoop, obj in CASES:
        for engine in ENGINES:
            w, weight, n = carried_wrench(engine, hand, scoop, obj)
            f = " ".join(f"{v:+.3f}" for v in w[:3])
            t = " ".join(f"{v:+.4f}" for v in w[3:])
            print(f"{engine:<8} {hand:<8} {scoop:<5} {obj:<9} {n:>5}  {f:<26} {t:<26} {weight:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
