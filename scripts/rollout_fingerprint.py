"""Fingerprint scripted ScoopGrasp-v0 rollouts, to check that a refactor left the physics untouched.

    python scripts/rollout_fingerprint.py --out /tmp/now.json --compare docs/fingerprints/rollouts.json

Runs 100 episodes (both hands × their catalog scoops and no scoop × 5 training objects × 2 seeds, random
wall angles) with the reference controller and hashes every observation, reward and ``info`` of each
(:func:`scoop_gym.validation.rollout_fingerprints`). Equal fingerprints mean bit-identical rollouts, so
every published table still holds. ``docs/fingerprints/rollouts.json`` holds those of the code behind the
published tables, with the machine and versions they were taken on; they are reproducible on one
machine, not across machines (numpy's BLAS kernels and PyBullet's builds round differently). After a
change that is meant to alter the physics, rerun the published studies and record new fingerprints
(``--out docs/fingerprints/rollouts.json``); ``--engine mujoco --out docs/fingerprints/rollouts-mujoco.json``
records the same episodes on the MuJoCo engine (again after a change to the port, with MUJOCO_MODEL_VERSION
bumped). Those of physics version 3 are kept in
``rollouts-v3.json``; they replay at commit 3957bcc (version 4 damped the joints and moved the SoftHand's
fingers). About 1.5 minutes on
one core.
"""

from __future__ import annotations

import argparse
import json
import sys

from scoop_gym import provenance
from scoop_gym.sim import ENGINES
from scoop_gym.sim.settings import MUJOCO_MODEL_VERSION, PHYSICS_VERSION
from scoop_gym.validation import fingerprint_drift, fingerprint_machine, rollout_fingerprints


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="where to write the fingerprints (JSON)")
    parser.add_argument("--compare", help="recorded fingerprints; exit 1 if any episode differs")
    parser.add_argument("--engine", default="pybullet", choices=ENGINES,
                        help="physics engine (default: pybullet); the file records it")
    args = parser.parse_args(argv)
    prints = rollout_fingerprints(engine=args.engine)
    machine = fingerprint_machine()
    with open(args.out, "w", encoding="utf-8") as fh:
        versions = {"physics_version": PHYSICS_VERSION, "engine": args.engine}
        if args.engine == "mujoco":
            versions["mujoco_model_version"] = MUJOCO_MODEL_VERSION
        json.dump({"machine": machine, "lock": provenance.describe()["lock"], **versions, "episodes": prints}, fh,
                  indent=1, sort_keys=True)
    print(f"{len(prints)} episodes, {sum(v[2] for v in prints.values())} successes -> {args.out}")
    if not args.compare:
        return 0
    with open(args.compare, encoding="utf-8") as fh:
        recorded = json.load(fh)
    reference = recorded["episodes"]
    differ = sorted(k for k in reference.keys() | prints.keys() if reference.get(k) != prints.get(k))
    for key in differ:
        print(f"differs: {key}: {reference.get(key)} -> {prints.get(key)}")
    print(f"{len(differ)} of {len(reference)} episodes differ")
    if recorded["machine"] == machine:
        return 1 if differ else 0
    # Another CPU or dependency set: bits may differ; the physics must not (validation.FINGERPRINT_TOLERANCE).
    drift = fingerprint_drift(prints, reference)
    print(f"recorded on {recorded['machine']}, this is {machine}: {drift.summary()}; "
          f"{'within' if drift.within_tolerance else 'OUTSIDE'} the tolerance for another machine")
    return 0 if drift.within_tolerance else 1


if __name__ == "__main__":
    sys.exit(main())
