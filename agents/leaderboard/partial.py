"""The board of the rows finished so far: ``scoop-gym leaderboard --partial DEST --out OUT``.

A full run takes hours and resumes across sessions; between them a reader wants what is done, with the same
statistics and the same page, marked as partial. A row is on it when every unit of it (each seed) is done; a
transfer column when the row's units on that engine are done (the run adds those once a track's first-engine
rows are all done, for its references and its best learned row). ``OUT`` is only read: a run may be writing it.
"""

from __future__ import annotations

import os
from dataclasses import replace
from pathlib import Path

from scoop_gym.jsonl import read_jsonl

from .manifest import make_plan
from .pauses import read_pauses, without_pauses
from .results import _groups, build_results


def partial_results(out: str | os.PathLike, quick: bool = False, tracks=None, hands=None, engines=None,
                    manifest: str | os.PathLike | None = None) -> dict:
    """The results (as :func:`~.results.build_results` makes them) of the rows of ``out``'s plan that are done, with
    ``partial``: the units done and planned, and each row still to run with its units done and planned.

    Raises:
        FileNotFoundError: ``out`` holds no ``runs.jsonl``.
        ValueError: no row of the plan is done yet.
    """
    from .run import RUNS_FILE, transfer_units

    plan = make_plan(quick, tracks, hands, engines, manifest)
    log = Path(out) / RUNS_FILE
    if not log.exists():
        raise FileNotFoundError(f"{log} does not exist: nothing has run in {out}")
    done = without_pauses({r["key"]: r for r in read_jsonl(log, "key")}, read_pauses(out))
    groups = _groups(plan.units)
    complete = {g for g, us in groups.items() if all(u.key in done for u in us)}
    if not complete:
        raise ValueError(f"no row of the plan is done yet in {out}")
    kept_keys = {u.key for g in complete for u in groups[g]}
    kept = replace(plan, units=[u for u in plan.units if u.key in kept_keys
                                or (u.kind == "artifact" and u.key in done)])
    transfer_groups = _groups(transfer_units(kept, done))
    transfers = [u for us in transfer_groups.values() if all(u.key in done for u in us) for u in us]
    results = build_results(kept, done, transfers)
    missing = [(g, us) for g, us in groups.items() if g not in complete]
    missing += [(g, us) for g, us in transfer_groups.items() if not all(u.key in done for u in us)]
    results["partial"] = {
        "units_done": sum(u.key in done for u in plan.units),
        "units_planned": len(plan.units),
        "still_to_run": [{"track": t, "policy": row, "hand": h, "engine": e,
                          "done": sum(u.key in done for u in us), "planned": len(us)}
                         for (t, row, h, e), us in missing],
    }
    return results
