"""Compare design runs pair by pair: ``python scripts/compare_runs.py GA_RUN OTHER_RUN [...]``.

Prints, over the pairs the runs share, each run's median objective, the number of pairs where the
first run (the GA) is better, and the median evaluations spent (equal with ``--budget-match``), generations and
seconds per pair (as the run recorded them: compare runs made on an equally loaded machine).
"""

import statistics
import sys
from pathlib import Path

from scoop_gym.agents.design.runner import DESIGNS_FILE, read_designs


def table(runs: list[str]) -> str:
    """The comparison as a Markdown table."""
    rows = [{r["pair"]: r for r in read_designs(Path(run) / DESIGNS_FILE)} for run in runs]
    base = rows[0]
    lines = ["| run | pairs | median objective | first run's median on these pairs | first run better on | ties "
             "| median evaluations | median generations | median s per pair |", "|---|---|---|---|---|---|---|---|---|"]
    for run, other in zip(runs, rows, strict=True):
        common = [k for k in other if k in base]
        if not common:
            lines.append(f"| {run} | 0 | — | — | — | — | — | — | — |")
            continue
        mine = [other[k]["objective"] for k in common]
        ref = [base[k]["objective"] for k in common]
        better = sum(a > b + 1e-9 for a, b in zip(ref, mine, strict=True))
        ties = sum(abs(a - b) <= 1e-9 for a, b in zip(ref, mine, strict=True))
        evals = statistics.median(other[k]["evaluations"] for k in common)
        generations = statistics.median(other[k]["generations"] for k in common)
        seconds = statistics.median(other[k]["seconds"] for k in common)
        lines.append(f"| {run} | {len(common)} | {statistics.median(mine):.3f} | {statistics.median(ref):.3f} "
                     f"| {better} | {ties} | {evals:.0f} | {generations:.0f} | {seconds:.2f} |")
    return "\n".join(lines) + "\n"


def main(runs: list[str]) -> int:
    if len(runs) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    print(table(runs), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
