"""Re-render the blocks of docs/*.md that come from a committed results file, so a page cannot drift from its data.

A block is

    <!-- rendered: KIND FILE -->
    ...what RENDERERS[KIND] makes of FILE (a JSON path relative to the repository)...
    <!-- /rendered -->

KINDs: ``exp1`` and ``versus`` (the ``result.json`` of ``scoop-gym experiment 1`` and of ``experiment 2|3``),
``selection`` (the ``selection.json`` of ``scoop-gym evaluate-selector``: its methods table and the comparison with
the reference), ``labels`` (the ``labels.json`` that ``scoop-gym collect`` writes beside a dataset), each rendered
with the command's own report function, less its heading; and ``table`` (``FILE#NAME``: one Markdown table of a
file of several, such as the ``docs/design/tables.json`` that ``scripts/design_tables.py`` builds from the design
study's run folders), ``cylinders`` (the JSON of ``scripts/softhand_cylinders.py``), ``leaderboard`` (the
``results.json`` of ``scoop-gym leaderboard``, copied with its ``curves/`` into a folder beside the page: the
board as the run's own ``leaderboard.md`` has it, less its title, its figures' paths from the page).

    python scripts/render_docs.py          # rewrite the blocks in place
    python scripts/render_docs.py --check  # exit 1 if a page differs from its rendering (tests/test_docs_tables.py)
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BLOCK = re.compile(r"(<!-- rendered: (\S+) (\S+) -->\n)(.*?)(<!-- /rendered -->)", flags=re.S)


def _body(report: str) -> str:
    """A report without its ``# heading`` line and the blank line after it."""
    lines = report.splitlines()
    if lines and lines[0].startswith("# "):
        lines = lines[2:] if len(lines) > 1 and not lines[1].strip() else lines[1:]
    return "\n".join(lines).strip() + "\n"


def _exp1(result: dict) -> str:
    from scoop_gym.agents.experiments.experiments import exp1_report

    return _body(exp1_report(result))


def _versus(result: dict) -> str:
    from scoop_gym.agents.experiments.experiments import versus_report

    return _body(versus_report(result))


def _selection(result: dict) -> str:
    from scoop_gym.agents.selector.evaluate import report

    return _body(report(result, per_object=False))  # the per-object table repeats Exp 1's view


def _labels(summary: dict) -> str:
    from scoop_gym.agents.selector.data import label_report

    return label_report(summary)


def _cylinders(rows: list[dict]) -> str:
    """``scripts/softhand_cylinders.py``'s result: per cylinder its search, test scenes and the chosen pose."""
    lines = ["| cylinder | gap | search (best pose) | test scenes | test scenes whose pose clears the wall | "
             "pose x, y, z mm; γ deg | failures |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        p = r["pose"]
        gap = "the scenes' (6–16 mm)" if r.get("gap") is None else f"{1e3 * r['gap']:.0f} mm"
        lines.append(f"| {r['object']} | {gap} | {r['successes']}/{r['trials']} | "
                     f"{r['test_successes']}/{r['test_trials']} | {r['test_trials_clear']}/{r['test_trials']} | "
                     f"{round(1e3 * p['x'])}, {round(1e3 * p['y'])}, {round(1e3 * p['z'])}; "
                     f"{round(math.degrees(p['yaw']))} | "
                     f"{', '.join(r['failures']) or 'none'} |")
    return "\n".join(lines) + "\n"


def _table(entry: dict) -> str:
    return entry["markdown"]


def _leaderboard(results: dict, folder: str) -> str:
    from scoop_gym.agents.leaderboard.render import render

    return render(results, image_prefix=f"{folder}/", title=False) + "\n"


RENDERERS = {"exp1": _exp1, "versus": _versus, "selection": _selection, "labels": _labels, "table": _table,
             "cylinders": _cylinders, "leaderboard": _leaderboard}


def render_page(text: str, root: Path = ROOT) -> str:
    """``text`` with every block re-rendered from its file."""
    def one(match: re.Match) -> str:
        opening, kind, source, _, closing = match.groups()
        if kind not in RENDERERS:
            raise ValueError(f"unknown rendered block kind {kind!r}; valid: {', '.join(RENDERERS)}")
        path, _, name = source.partition("#")  # FILE#NAME: one entry of a file of several tables
        result = json.loads((root / path).read_text(encoding="utf-8"))
        if name:
            if name not in result:
                raise ValueError(f"{path} has no table {name!r}; it has {', '.join(result)}")
            result = result[name]
        if kind == "leaderboard":  # its figures are files beside its results, linked from the page's folder
            return opening + _leaderboard(result, Path(path).parent.relative_to("docs").as_posix()) + closing
        return opening + RENDERERS[kind](result) + closing
    return BLOCK.sub(one, text)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only compare; exit 1 on a difference")
    args = parser.parse_args(argv)
    stale = []
    for page in sorted((ROOT / "docs").glob("*.md")):
        text = page.read_text(encoding="utf-8")
        new = render_page(text)
        if new != text:
            stale.append(page.name)
            if not args.check:
                page.write_text(new, encoding="utf-8")
    if stale:
        print(("differs from its data: " if args.check else "re-rendered: ") + ", ".join(stale))
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
