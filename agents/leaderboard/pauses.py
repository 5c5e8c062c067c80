"""Pauses of a leaderboard run from outside, left out of its units' wall times.

A unit's ``wall_seconds`` runs from its start to its record. A run stopped from outside for a while (``kill -STOP``
on its processes, say, to take a benchmark on quiet cores, then ``kill -CONT``) would count the stop in every unit
in flight. ``OUT/pauses.jsonl`` lists such pauses, one per line, ``{"start": ISO time, "end": ISO time, "why":
...}`` (UTC, as the records' ``finished``); each unit's wall time loses its overlap with them. A pause between
sessions needs no entry: the units in flight then were killed, and ran again whole.
"""

from __future__ import annotations

import json
import os
from datetime import datetime
from pathlib import Path

PAUSES_FILE = "pauses.jsonl"


def read_pauses(out: str | os.PathLike) -> list[tuple[float, float]]:
    """The pauses of ``out`` as ``(start, end)`` POSIX seconds (none if the file is absent).

    Raises:
        ValueError: a line that is not a pause (with its number), or one that ends before it starts.
    """
    path = Path(out) / PAUSES_FILE
    if not path.exists():
        return []
    pauses = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip():
            continue
        try:
            entry = json.loads(line)
            start, end = (datetime.fromisoformat(entry[k]).timestamp() for k in ("start", "end"))
        except (ValueError, KeyError, TypeError) as error:
            raise ValueError(f"{path}:{number}: a pause is {{\"start\": ISO time, \"end\": ISO time}}: "
                             f"{error}") from error
        if end < start:
            raise ValueError(f"{path}:{number}: the pause ends before it starts")
        pauses.append((start, end))
    return pauses


def active_seconds(record: dict, pauses: list[tuple[float, float]]) -> float:
    """``record``'s wall seconds less its overlap with ``pauses`` (it ran from ``finished − wall_seconds``)."""
    wall = float(record["wall_seconds"])
    if not pauses:
        return wall
    end = datetime.fromisoformat(record["finished"]).timestamp()
    start = end - wall
    paused = sum(max(0.0, min(end, b) - max(start, a)) for a, b in pauses)
    return wall - paused


def without_pauses(records: dict[str, dict], pauses: list[tuple[float, float]]) -> dict[str, dict]:
    """``records`` with each ``wall_seconds`` less its pauses (copies where it changes; ``paused_seconds`` says
    how much)."""
    out = {}
    for key, record in records.items():
        active = active_seconds(record, pauses)
        if active != record["wall_seconds"]:
            record = {**record, "wall_seconds": active, "paused_seconds": record["wall_seconds"] - active}
        out[key] = record
    return out
