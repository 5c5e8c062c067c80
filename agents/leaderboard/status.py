"""How far a leaderboard run has got, without running anything: ``scoop-gym leaderboard --status --out OUT``.

A full run takes hours and resumes across sessions, so a user wants to know, before starting another session,
what is done and roughly what is left. Per row (track, policy, hand, engine): units finished of the plan's, the
worker time they took, and an estimate of what the unfinished ones will take, from the first of: the median wall
time of the row's finished units; a learned row's budget at the median rate (s per env step) of the finished units
of the same algorithm on the same track and hand, else on the other hand; for a transfer unit, the median of the
finished transfer units of the same track, hand and engine (every policy of a track is evaluated on the same fixed
episodes, so what a transfer unit costs is the engine's trials, hardly the policy); the median of the same policy's
finished units on the other hand. Otherwise unknown. The transfer units (the other engines' column) are decided by
the first results: a track and hand's are counted once its units on the first engine are all done.
"""

from __future__ import annotations

import os
import statistics
from dataclasses import dataclass
from pathlib import Path

from scoop_gym.jsonl import read_jsonl

from .manifest import make_plan
from .pauses import read_pauses, without_pauses


@dataclass
class RowStatus:
    """One row's progress: units done of ``total``, their worker seconds, and the estimate for the rest."""

    track: str
    row: str
    hand: str
    engine: str
    done: int
    total: int
    seconds_done: float
    seconds_left: float | None  # None: nothing to estimate from
    estimated_from: str  # "this row", an algorithm's rate, "the track's transfers", "the other hand"; "": none


def run_status(out: str | os.PathLike, quick: bool = False, tracks=None, hands=None, engines=None,
               manifest: str | os.PathLike | None = None) -> list[RowStatus]:
    """The progress of each row of the plan in ``out`` (read from ``out/runs.jsonl``; a run may be writing it)."""
    from .run import RUNS_FILE, transfer_units

    plan = make_plan(quick, tracks, hands, engines, manifest)
    log = Path(out) / RUNS_FILE
    done = {row["key"]: row for row in read_jsonl(log, "key")} if log.exists() else {}
    done = without_pauses(done, read_pauses(out))
    settled = {(u.track, u.hand) for u in plan.units if u.kind != "artifact"}
    settled -= {(u.track, u.hand) for u in plan.units if u.kind != "artifact" and u.key not in done}
    transfers = [u for u in transfer_units(plan, done) if (u.track, u.hand) in settled]
    groups: dict[tuple, list] = {}
    for u in plan.units + transfers:
        groups.setdefault((u.track, u.row, u.hand, u.engine), []).append(u)
    seconds = {g: [done[u.key]["wall_seconds"] for u in us if u.key in done] for g, us in groups.items()}
    # Seconds per env step of each finished learned unit, by (track, algorithm, hand).
    rates: dict[tuple, list[float]] = {}
    for us in groups.values():
        for u in us:
            record = done.get(u.key)
            if record and u.kind == "learned" and record.get("train", {}).get("env_steps"):
                rates.setdefault((u.track, u.spec["row"]["algo"], u.hand), []).append(
                    record["wall_seconds"] / record["train"]["env_steps"])
    out_rows = []
    for (track, row, hand, engine), us in groups.items():
        finished = seconds[(track, row, hand, engine)]
        left = len(us) - len(finished)
        estimate, source = (0.0, "") if not left else _estimate(us[0], left, finished, hand, seconds, rates)
        out_rows.append(RowStatus(track, row, hand, engine, len(finished), len(us), float(sum(finished)),
                                  estimate, source))
    return out_rows


def _estimate(unit, left: int, finished: list[float], hand: str, seconds: dict, rates: dict):
    """``(seconds, source)`` for ``left`` unfinished units like ``unit`` (:func:`run_status`'s rules)."""
    if finished:
        return left * statistics.median(finished), "this row"
    if unit.kind == "transfer":  # a transfer engine's units are all transfers
        transfers = [s for (t, r, h, e), ss in seconds.items() if (t, h, e) == (unit.track, hand, unit.engine)
                     for s in ss]
        if transfers:
            return left * statistics.median(transfers), "the track's transfers"
    if unit.kind == "learned" and unit.spec["row"].get("steps"):
        algo = unit.spec["row"]["algo"]
        for h, source in ((hand, f"{algo}'s rate"), (None, f"{algo}'s rate on the other hand")):
            same = [r for (t, a, hh), rs in rates.items() if (t, a) == (unit.track, algo)
                    and (hh == hand if h else hh != hand) for r in rs]
            if same:
                return left * unit.spec["row"]["steps"] * statistics.median(same), source
    others = [s for (t, r, h, e), ss in seconds.items()
              if (t, r, e) == (unit.track, unit.row, unit.engine) and h != hand for s in ss]
    if others:
        return left * statistics.median(others), "the other hand"
    return None, ""


def format_status(rows: list[RowStatus], workers: int = 2) -> str:
    """A table of :func:`run_status`'s rows and the totals (hours of worker time; elapsed on ``workers``)."""
    def hours(s: float) -> str:
        return f"{s / 3600:.2f} h"

    lines = [f"{'track':8s} {'policy':18s} {'hand':9s} {'engine':9s} {'done':>7s} {'spent':>9s} {'left (est.)':>12s}"]
    for r in rows:
        left = "–" if r.seconds_left is None else hours(r.seconds_left)
        mark = f" ({r.estimated_from})" if r.estimated_from not in ("", "this row") else ""
        lines.append(f"{r.track:8s} {r.row:18s} {r.hand:9s} {r.engine:9s} {r.done:>3d}/{r.total:<3d} "
                     f"{hours(r.seconds_done):>9s} {left:>12s}{mark}")
    done, total = sum(r.done for r in rows), sum(r.total for r in rows)
    spent = sum(r.seconds_done for r in rows)
    known = [r.seconds_left for r in rows if r.seconds_left is not None]
    unknown = sum(r.total - r.done for r in rows if r.seconds_left is None)
    left = sum(known)
    lines.append(f"{done} of {total} units done, {hours(spent)} of worker time spent; about {hours(left)} of worker "
                 f"time left ({hours(left / workers)} on {workers} workers)"
                 + (f", and {unknown} units with nothing to estimate from" if unknown else "")
                 + "; a track's units on the other engines are added once its first-engine units are done")
    return "\n".join(lines)
