"""Tables in docs/ that are marked as rendered from a committed results file are exactly that rendering: a page
cannot drift from its data (``<!-- table: FILE -->`` followed by the table)."""

from __future__ import annotations

import json
import re
from pathlib import Path

from scoop_gym.stats import markdown_table

DOCS = Path(__file__).resolve().parents[1] / "docs"
MARK = re.compile(r"<!-- table: (\S+) -->\n((?:\|.*\|\n)+)")


def test_every_marked_table_is_its_results_file_rendered():
    found = 0
    for page in sorted(DOCS.glob("*.md")):
        for source, table in MARK.findall(page.read_text()):
            rows = json.loads((DOCS.parent / source).read_text())
            assert table.strip() == markdown_table(rows), f"{page.name}: the table of {source} was edited by hand"
            found += 1
    assert found >= 2  # the discrimination tables of results.md


def test_the_rendering_pools_trials_for_the_mean():
    rows = [{"scoop": "A", "object": "x", "trials": 2, "successes": 2, "success_rate": 1.0},
            {"scoop": "A", "object": "y", "trials": 6, "successes": 0, "success_rate": 0.0}]
    table = markdown_table(rows).splitlines()
    assert table[0] == "| scoop | x | y | **mean** |"
    assert table[2] == "| A | 100% | 0% | **25%** |"


def test_the_engine_agreement_table_is_its_results_file_rendered():
    from scoop_gym.validation import engine_table

    text = (DOCS / "engines.md").read_text()
    source, block = re.search(r"<!-- engines: (\S+) -->\n(.*?)\n\n!\[", text, flags=re.S).groups()
    result = json.loads((DOCS.parent / source).read_text())["engines"]
    assert block.strip() == engine_table(result).strip()
