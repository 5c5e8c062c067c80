"""Does the SoftHand grasp standing 70–80 mm cylinders without a scoop, as a real SoftHand does? (issue 13)

    python scripts/softhand_cylinders.py --workers 2 --out runs/softhand-cylinders.json
    python scripts/softhand_cylinders.py --workers 2 --gap 0.1 --out runs/softhand-cylinders-room.json

Three standing cylinders (70, 75 and 80 mm across, 120 mm tall, 0.2 kg, μ 0.5) beside the wall: at the scenes'
own gap (6–16 mm, against it) or at ``--gap``. For each, Exp 3's pose search
(``agents.experiments.no_scoop.optimize_pose``, default sizes) picks the best no-scoop hand pose on search scenes;
the pose is then judged on 10 test scenes drawn under another seed (one trial each), as Exp 3 judges it. Prints
the search's and the test's success per cylinder, and the test's success over the trials where the pose clears
the wall (not ended ``hand_in_wall``). About 3 min on 2 loaded workers.
"""

from __future__ import annotations

import argparse
import json
import sys

from scoop_gym.agents.experiments.no_scoop import PoseSearchSettings, optimize_pose, pose_trials
from scoop_gym.agents.selector.collect import make_entries

from scoop_gym.objects import ObjectSpec
from scoop_gym.trials import run_specs

CYLINDERS = [ObjectSpec(name=f"cylinder_{d}mm", mass=0.2, friction=0.5, shape="cylinder",
                        params={"radius": d / 2000.0, "height": 0.12}) for d in (70, 75, 80)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scenes", type=int, default=10, help="test scenes per cylinder (default: 10)")
    parser.add_argument("--gap", type=float, default=None,
                        help="object-to-wall distance, m (default: the scenes' own, 6–16 mm; at most 0.1)")
    parser.add_argument("--out", help="also write the poses and outcomes (JSON)")
    args = parser.parse_args(argv)
    found = optimize_pose("softhand", CYLINDERS, PoseSearchSettings(gap=args.gap), workers=args.workers,
                          progress=True)
    poses = {r.object: r.pose for r in found}
    scenes = [{"object": e.obj.name, "seed": e.seed, "wall_angle": e.wall_angle, "object_yaw": e.object_yaw}
              for e in make_entries(CYLINDERS, args.scenes, seed=1)]
    specs = pose_trials("softhand", poses, scenes, {o.name: o for o in CYLINDERS}, trials=1, gap=args.gap)
    outcomes = run_specs(specs, workers=args.workers, progress=True, desc="test scenes")
    report = []
    for r in found:
        mine = [o for s, o in zip(specs, outcomes, strict=True) if s.obj.name == r.object]
        wins = sum(o.success for o in mine)
        clear = sum(o.failure_reason != "hand_in_wall" for o in mine)
        reasons = sorted({o.failure_reason for o in mine if not o.success})
        print(f"{r.object}: pose {r.pose.to_dict()}; search {r.successes}/{r.trials}; "
              f"test {wins}/{len(mine)}, {wins}/{clear} where the pose clears the wall "
              f"(failures: {', '.join(reasons) or 'none'})")
        report.append({**r.to_dict(), "gap": args.gap, "test_successes": wins, "test_trials": len(mine),
                       "test_trials_clear": clear, "failures": reasons})
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            json.dump(report, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
