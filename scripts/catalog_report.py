"""Success of whole catalogs from ``scoop-gym evaluate`` rows.

``python scripts/catalog_report.py RESULTS.json GROUP [GROUP ...]``: a GROUP is a name prefix ending in ``-``
(``gii-`` takes ``gii-1``, ``gii-2``, ...) or a comma list of scoop names (``1A,1B,1C``, ``OS``, ``none``). For
each group: the mean success over its scoops and objects, and the mean over objects of its best scoop per object
(what a perfect selector would reach), with a 95 % Wilson interval and the number of trials behind each.
"""

import json
import statistics
import sys
from collections import defaultdict

from scoop_gym.stats import wilson_interval


def members(group: str, scoops: set[str]) -> list[str]:
    if group.endswith("-"):
        return sorted(s for s in scoops if s.startswith(group))
    return [s for s in group.split(",") if s in scoops]


def table(results: str, groups: list[str]) -> str:
    """The catalogs' success as a Markdown table."""
    rows = json.load(open(results, encoding="utf-8"))
    rate = {(r["scoop"], r["object"]): (r["successes"], r["trials"]) for r in rows}
    scoops = {r["scoop"] for r in rows}
    objects = sorted({r["object"] for r in rows})
    lines = ["| catalog | scoops | mean success [95% CI] | best scoop per object | trials |", "|---|---|---|---|---|"]
    for group in groups:
        names = members(group, scoops)
        if not names:
            lines.append(f"| {group} | (none in the results) | — | — | — |")
            continue
        per_object = defaultdict(list)
        total_ok = total_n = 0
        for s in names:
            for o in objects:
                ok, n = rate.get((s, o), (0, 0))
                if n:
                    per_object[o].append(ok / n)
                    total_ok, total_n = total_ok + ok, total_n + n
        best = statistics.mean(max(v) for v in per_object.values())
        lo, hi = wilson_interval(total_ok, total_n)
        label = group.rstrip("-") if group.endswith("-") and group not in scoops else group  # "1A-" may be a scoop
        lines.append(f"| {label} | {', '.join(names)} | "
                     f"{total_ok / total_n:.0%} [{lo:.0%}, {hi:.0%}] | {best:.0%} | {total_n} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    print(table(argv[0], argv[1:]), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
