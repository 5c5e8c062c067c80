"""The trial log's reader: a resumable JSONL file of finished trials, one row ``{key, outcome}`` per trial."""

from __future__ import annotations

import os
from dataclasses import MISSING, fields

from scoop_gym.jsonl import read_jsonl
from scoop_gym.trials.spec import TrialOutcome


def read_log(path: str | os.PathLike) -> dict[str, TrialOutcome]:
    """Finished trials of a JSONL trial log by key.

    One rule for every resumable log (:func:`scoop_gym.jsonl.read_jsonl`): the first row of a key wins, and
    lines that do not parse (a torn last line after a kill) are skipped.

    Outcome fields that a row lacks take :class:`TrialOutcome`'s defaults, so a field added with a default
    keeps older logs valid.

    Raises:
        ValueError: a row without an outcome, or whose outcome has fields :class:`TrialOutcome` does not know
            or lacks one that has no default (a log of another version of the code): resuming from it would
            otherwise run every trial again without a word.
    """
    known = {f.name for f in fields(TrialOutcome)}
    required = {f.name for f in fields(TrialOutcome) if f.default is MISSING and f.default_factory is MISSING}
    done: dict[str, TrialOutcome] = {}
    for row in read_jsonl(path, "key"):
        outcome = row.get("outcome")
        if not isinstance(outcome, dict):
            raise ValueError(f"{path}: the row of trial {row['key']!r} holds no outcome; not a trial log?")
        unknown, missing = sorted(outcome.keys() - known), sorted(required - outcome.keys())
        if unknown or missing:
            raise ValueError(f"{path}: the outcome of trial {row['key']!r} does not fit TrialOutcome (unknown "
                             f"fields {unknown}, missing {missing}); the log was written by another version of "
                             "scoop_gym: move it away to run its trials again")
        done[row["key"]] = TrialOutcome(**outcome)
    return done
