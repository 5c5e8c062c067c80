"""Fingerprint scripted ScoopGrasp-v0 rollouts, to check that a refactor left the physics untouched.

    python scripts/rollout_fingerprint.py --out before.json      # on the old code
    python scripts/rollout_fingerprint.py --out after.json --compare before.json

Runs 100 episodes (both hands × their catalog scoops and no scoop × 5 training objects × 2 seeds, random
wall angles) with the reference controller and hashes every observation, reward and ``info`` of each.
Equal fingerprints mean bit-identical rollouts, so every published table still holds. They are
reproducible on one machine, not across machines: numpy's BLAS kernels and PyBullet's builds round
differently. About 40 s on one core.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys

import numpy as np

from scoop_gym.control.scripted import ScoopGraspController
from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

SCOOPS = {"ssg": ["OS", "1A", "1B", "1C", None], "softhand": ["2A", "2B", "2C", "2D", None]}
OBJECTS = ["tea_box", "coffee_mug", "plush_toy", "drink_can", "foam_ball"]
SEEDS_PER_OBJECT = 2


def fingerprints() -> dict[str, list]:
    """``"hand/scoop/object/seed" -> [hash, steps, is_success, failure_reason]`` for every episode."""
    out: dict[str, list] = {}
    for hand, scoops in SCOOPS.items():
        env = ScoopGraspEnv(hand=hand, object=OBJECTS[0])
        try:
            for scoop in scoops:
                for i, obj in enumerate(OBJECTS):
                    for k in range(SEEDS_PER_OBJECT):
                        seed = 100 * i + k
                        obs, info = env.reset(seed=seed, options={"scoop": scoop, "object": obj, "wall_angle": None})
                        controller = ScoopGraspController(env.control_dt)
                        digest = hashlib.sha256(obs.tobytes())
                        steps = 0
                        while True:
                            obs, reward, terminated, truncated, info = env.step(controller(obs))
                            steps += 1
                            digest.update(obs.tobytes())
                            digest.update(np.float64(reward).tobytes())
                            digest.update(json.dumps(info, sort_keys=True, default=str).encode())
                            if terminated or truncated:
                                break
                        out[f"{hand}/{scoop}/{obj}/{seed}"] = [digest.hexdigest()[:16], steps, info["is_success"],
                                                               info["failure_reason"]]
        finally:
            env.close()
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="where to write the fingerprints (JSON)")
    parser.add_argument("--compare", help="fingerprints of the reference code; exit 1 if any episode differs")
    args = parser.parse_args(argv)
    prints = fingerprints()
    with open(args.out, "w", encoding="utf-8") as fh:
        json.dump(prints, fh, indent=1, sort_keys=True)
    successes = sum(v[2] for v in prints.values())
    print(f"{len(prints)} episodes, {successes} successes -> {args.out}")
    if args.compare:
        with open(args.compare, encoding="utf-8") as fh:
            reference = json.load(fh)
        differ = sorted(k for k in reference.keys() | prints.keys() if reference.get(k) != prints.get(k))
        for key in differ:
            print(f"differs: {key}: {reference.get(key)} -> {prints.get(key)}")
        print(f"{len(differ)} of {len(reference)} episodes differ")
        return 1 if differ else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
