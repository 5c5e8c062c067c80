"""What the docs' table scripts share (``design_tables.py``, ``results_tables.py``): a file of named Markdown tables,
each stored with the command that reproduces it, for ``render_docs.py``'s ``table`` blocks."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path


class TableFile:
    """Named tables, ``{name: {"command": ..., "markdown": ...}}``; a table whose input file is missing is left out,
    and the script says which."""

    def __init__(self) -> None:
        self.tables: dict[str, dict[str, str]] = {}

    def add(self, name: str, command: str, make: Callable[[], str]) -> None:
        try:
            self.tables[name] = {"command": command, "markdown": make()}
        except FileNotFoundError as missing:
            print(f"{name}: skipped ({missing.filename} is missing)", file=sys.stderr)


def main(build: Callable[[Path], TableFile], description: str, default_out: str, argv=None) -> int:
    """``--runs`` (the output files' folder) and ``--out`` (the JSON written), then ``build``."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--runs", default="runs/v5", help="the folder the commands wrote into (default: runs/v5)")
    parser.add_argument("--out", default=default_out)
    args = parser.parse_args(argv)
    tables = build(Path(args.runs)).tables
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(tables, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    print(f"{len(tables)} tables -> {out}")
    return 0
