"""Render docs/sensitivity.md from the committed results of the sensitivity study.

    python scripts/sensitivity_page.py        # docs/sensitivity/results.json (+ agreement.json) -> docs/sensitivity.md

After a new run (`scoop-gym validate --what sensitivity --workers 2 --out runs/v5/sensitivity/sensitivity.json`),
copy its results file and plots into docs/sensitivity/ (`--copy RUN.json` does it), and the engines study's summary
(`validate --what engines`) into docs/sensitivity/agreement.json; tests/test_sensitivity.py renders the page again
and compares.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from scoop_gym.agents.sensitivity.report import page

DOCS = Path(__file__).resolve().parents[1] / "docs"
FOLDER = DOCS / "sensitivity"
COMMAND = "scoop-gym validate --what sensitivity --workers 2 --out runs/v5/sensitivity/sensitivity.json"
AGREEMENT_KEYS = ("agreement", "trial_agreement", "tolerance", "physics_version", "trials", "wall_angles")


def build() -> str:
    """The page, from docs/sensitivity/results.json and, if present, agreement.json."""
    result = json.loads((FOLDER / "results.json").read_text())
    agreement_file = FOLDER / "agreement.json"
    agreement = json.loads(agreement_file.read_text()) if agreement_file.is_file() else None
    return page(result, agreement, command=COMMAND, images="sensitivity/")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--copy", default=None, help="a study's results file: copy it and its plots in first")
    parser.add_argument("--agreement", default=None, help="a `validate --what engines --out` file: keep its summary")
    args = parser.parse_args(argv)
    FOLDER.mkdir(exist_ok=True)
    if args.copy:
        source = Path(args.copy)
        result = json.loads(source.read_text())
        for name in result["plots"].values():
            shutil.copyfile(source.with_name(name), FOLDER / name)
        (FOLDER / "results.json").write_text(json.dumps(result, indent=1) + "\n")
    if args.agreement:
        engines = json.loads(Path(args.agreement).read_text())["engines"]
        summary = {k: engines[k] for k in AGREEMENT_KEYS if k in engines}
        (FOLDER / "agreement.json").write_text(json.dumps(summary, indent=1) + "\n")
    (DOCS / "sensitivity.md").write_text(build())
    print(f"-> {DOCS / 'sensitivity.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
