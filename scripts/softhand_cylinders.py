"""Does the SoftHand grasp standing 70–80 mm cylinders without a scoop, as a real SoftHand does? (issue 13)

    python scripts/softhand_cylinders.py --workers 2 --out runs/softhand-cylinders.json
    python scripts/softhand_cylinders.py --workers 2 --gap 0.1 --out runs/softhand-cylinders-room.json

Three standing cylinders (70, 75 and 80 mm across, 120 mm tall, 0.2 kg, μ 0.5) beside the wall: at the scenes'
own gap (6–16 mm, against it) or at ``--gap``. For each, Exp 3's pose search
(``agents.experiments.no_scoop.optimize_pose``, default sizes) picks the best no-scoop hand pose on search scenes;
the pose is then judged on 10 test scenes drawn under another seed (one trial each), as Exp 3 judges it. Prints
the search's and the test's success per cylinder, and the test's success over the trials where the pose clears
the wall (not ended ``hand_in_wall``). First it prints how far the open hand clears the wall, in the best of 361
turns, with a cylinder's centre under the hand's grasp centre (at the gap given, or at the scenes' 6 and 16 mm):
whether the wall leaves room for the power grasp at all. About 3 min on 2 loaded workers.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

from scoop_gym.agents.experiments.no_scoop import PoseSearchSettings, optimize_pose, pose_trials
from scoop_gym.agents.selector.collect import make_entries

from scoop_gym.control.pose_grasp import grasp_centre, pose_for_object_at, wall_clearance
from scoop_gym.hands import get_hand
from scoop_gym.objects import ObjectSpec
from scoop_gym.trials import run_specs

CYLINDERS = [ObjectSpec(name=f"cylinder_{d}mm", mass=0.2, friction=0.5, shape="cylinder",
                        params={"radius": d / 2000.0, "height": 0.12}) for d in (70, 75, 80)]


def best_clearance(obj: ObjectSpec, gap: float, turns: int = 361) -> float:
    """The open SoftHand's largest clearance to the wall (m; negative: in it) over ``turns`` hand turns, with the
    cylinder's centre under the grasp centre and the cylinder ``gap`` (m) from the wall."""
    spec = get_hand("softhand")
    under, centre_w = grasp_centre(spec), (-(obj.params["radius"] + gap), 0.0, 0.0)  # {W}: wall face at x = 0
    yaws = (-math.pi + 2 * math.pi * k / (turns - 1) for k in range(turns))
    return max(wall_clearance(spec, pose_for_object_at(under, 0.0, yaw), centre_w, obj.params["height"])
               for yaw in yaws)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--scenes", type=int, default=10, help="test scenes per cylinder (default: 10)")
    parser.add_argument("--gap", type=float, default=None,
                        help="object-to-wall distance, m (default: the scenes' own, 6–16 mm; at most 0.1)")
    parser.add_argument("--out", help="also write the poses and outcomes (JSON)")
    args = parser.parse_args(argv)
    for obj in CYLINDERS:
        gaps = (0.006, 0.016) if args.gap is None else (args.gap,)
        print(f"{obj.name}: with its centre under the grasp centre the open hand clears the wall by at most "
              + ", ".join(f"{best_clearance(obj, g) * 1e3:+.1f} mm at a {g * 1e3:.0f} mm gap" for g in gaps))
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
