"""Append-only JSONL logs that survive a kill: what every resumable long run writes.

A row is written whole, flushed and fsynced as soon as it is known. A kill can tear at most
the last line; readers skip lines that do not parse, and the next writer ends such a line
first so that its own rows start clean.

:func:`pin_settings` keeps the settings a log was started with beside it, so that a resume with
other settings is refused instead of mixing rows of two runs.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager


def read_jsonl(path: str | os.PathLike, key: str) -> list[dict]:
    """The rows of a JSONL log, one per ``row[key]`` (the first wins); torn or foreign lines are skipped."""
    rows: dict = {}
    if not os.path.exists(path):
        return []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                row = json.loads(line)
                rows.setdefault(row[key], row)
            except (json.JSONDecodeError, KeyError, TypeError):
                continue
    return list(rows.values())


@contextmanager
def appender(path: str | os.PathLike, after: Callable[[dict], None] | None = None) -> Iterator[Callable[[dict], None]]:
    """``with appender(path) as append: append(row)`` — each row a whole line, flushed and fsynced.

    ``after(row)`` runs once each row is on disk (e.g. a progress bar update).
    """
    with open(path, "a+", encoding="utf-8") as fh:
        if fh.tell() > 0:
            fh.seek(fh.tell() - 1)
            if fh.read(1) != "\n":
                fh.write("\n")  # end a line torn by a kill, so the next row starts clean

        def append(row: dict) -> None:
            fh.write(json.dumps(row) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
            if after is not None:
                after(row)

        yield append


def pin_settings(path: str | os.PathLike, settings: dict, what: str, legacy: dict | None = None) -> None:
    """Write ``settings`` to ``path`` (JSON) the first time; later, refuse any that differ from those stored.

    Only the keys of ``settings`` are compared (a stored file may hold more). ``what`` names the run in the
    error, e.g. ``"a design run"``. ``legacy`` gives the values to assume for keys that a stored file lacks
    (settings added after it was written).

    Raises:
        ValueError: the stored settings differ; the message lists each differing key as (stored, asked).
    """
    from scoop_gym.atomic import atomic_write_json

    if not os.path.exists(path):
        atomic_write_json(path, settings)
        return
    with open(path, encoding="utf-8") as fh:
        theirs = json.load(fh)
    legacy = legacy or {}
    diff = {k: (theirs.get(k, legacy.get(k)), v) for k, v in settings.items() if theirs.get(k, legacy.get(k)) != v}
    if diff:
        folder = os.path.dirname(os.fspath(path)) or "."
        raise ValueError(f"{folder} holds {what} with other settings {diff} (stored, asked); use another --out "
                         "or the same settings")
