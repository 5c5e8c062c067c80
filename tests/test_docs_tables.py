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


def _render_docs():
    import importlib.util

    spec = importlib.util.spec_from_file_location("render_docs", DOCS.parent / "scripts" / "render_docs.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_rendered_block_is_its_results_file_rendered():
    # The experiments' and the selector's tables come from the result files their commands wrote, committed under
    # docs/: `python scripts/render_docs.py` rewrites them, and a hand edit fails here.
    render = _render_docs()
    blocks = 0
    for page in sorted(DOCS.glob("*.md")):
        text = page.read_text()
        blocks += len(render.BLOCK.findall(text))
        assert render.render_page(text) == text, f"{page.name}: run python scripts/render_docs.py"
    assert blocks >= 6  # Exp 1 and the selection on each hand, Exp 2 (SSG), Exp 3 (SoftHand)


def test_a_rendered_block_follows_its_file(tmp_path):
    render = _render_docs()
    result = {"experiment": 2, "hand": "ssg", "scoops": ["1A", "OS"], "trials_per_scene": 5, "reference": "OS",
              "overall": {"selected": {"successes": 3, "trials": 5, "rate": 0.6, "ci95": [0.23, 0.88]},
                          "reference": {"successes": 1, "trials": 5, "rate": 0.2, "ci95": [0.04, 0.62]}},
              "per_object": {}}
    (tmp_path / "r.json").write_text(json.dumps(result))
    page = "text\n<!-- rendered: versus r.json -->\nstale\n<!-- /rendered -->\nmore\n"
    out = render.render_page(page, root=tmp_path)
    assert "stale" not in out and out.startswith("text\n<!-- rendered: versus r.json -->\n") and "more" in out
    assert "**Overall: selected" in out and "# Exp 2" not in out  # the report's body, not its heading
    assert render.render_page(out, root=tmp_path) == out
    import pytest

    with pytest.raises(ValueError, match="unknown rendered block kind"):
        render.render_page("<!-- rendered: chart r.json -->\n<!-- /rendered -->", root=tmp_path)
    # FILE#NAME: one table of a file of several, each stored with the command behind it
    (tmp_path / "t.json").write_text(json.dumps({"a": {"command": "x", "markdown": "| a |\n|---|\n| 1 |\n"}}))
    assert render.render_page("<!-- rendered: table t.json#a -->\nold\n<!-- /rendered -->", root=tmp_path) == \
        "<!-- rendered: table t.json#a -->\n| a |\n|---|\n| 1 |\n<!-- /rendered -->"
    with pytest.raises(ValueError, match="has no table 'b'"):
        render.render_page("<!-- rendered: table t.json#b -->\n<!-- /rendered -->", root=tmp_path)
