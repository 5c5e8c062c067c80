"""The leaderboard table from evaluation files (``eval*.json`` of runs, baseline JSONs): one Markdown row each.

    python -m scoop_gym.agents.rl.leaderboard runs/rl/*/eval*.json runs/rl/baselines/*.json
"""

from __future__ import annotations

import json
import sys
from pathlib import Path


def row(summary: dict) -> str:
    lo, hi = summary["ci95"]
    steps = summary.get("train_env_steps") or 0
    wall = summary.get("train_wall_seconds") or 0.0
    kw = summary.get("env_kwargs", {})
    where = ", ".join(f"{k}={v}" for k, v in kw.items() if k != "hand")
    return (f"| {summary['env_id']} | {summary['policy']} | {summary['hand']} | {where} | "
            f"{summary['success_rate']:.0%} [{lo:.0%}, {hi:.0%}] | {summary['mean_return']:.3f} | "
            f"{summary['episodes']} | {steps:,} | {wall / 60:.1f} min |")


HEADER = ("| env | policy | hand | eval env | success [95 % CI] | mean return | episodes | train env steps | "
          "train wall |\n|---|---|---|---|---|---|---|---|---|")


def main(argv=None) -> int:
    paths = [Path(p) for p in (argv if argv is not None else sys.argv[1:])]
    print(HEADER)
    for p in sorted(paths):
        print(row(json.loads(p.read_text(encoding="utf-8"))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
