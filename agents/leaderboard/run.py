"""``scoop-gym leaderboard``: run a plan into ``OUT``, resumably, and write its results, curves and page.

``OUT`` holds:

* ``runs.jsonl`` — one record per finished unit (:mod:`.units`), appended as it finishes
  (:func:`scoop_gym.jsonl.appender`: whole lines, fsynced) and keyed by the hash of everything the unit depends
  on (:mod:`.manifest`). A re-run skips every unit whose key is there: a kill costs the units in flight only.
* ``units/<unit>/`` — the run folders of learned units (model, monitor logs, config, curve), their ``eval-*.json``;
  ``data/<unit>/`` — the ``select`` track's dataset and CNN;
* ``results.json`` (:mod:`.results`), ``curves/<track>-<hand>-<engine>.png`` (:mod:`.curves`) and
  ``leaderboard.md`` (:func:`.render.render` of ``results.json``);
* optionally ``pauses.jsonl``, stops of the run from outside, left out of the units' wall times (:mod:`.pauses`).

The whole run holds ``OUT``'s lock (:func:`scoop_gym.runlock.exclusive_run`): one writer per folder. Units run
in dependency order, in waves: the artifacts (in this process: collection has its own pool), then every unit
whose dependencies are done, ``workers`` at a time (:func:`scoop_gym.parallel.run_tasks`; with several workers
training uses DummyVecEnv, which trains the same policy), then the transfer units (the references, and each
track's best learned row, on the other engines), which need the first results.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from scoop_gym.atomic import atomic_write_bytes, atomic_write_json, atomic_write_text
from scoop_gym.jsonl import appender, read_jsonl
from scoop_gym.runlock import exclusive_run

from .manifest import Plan, Unit, make_plan, transfer_unit
from .pauses import read_pauses, without_pauses
from .render import render
from .results import CURVES_DIR, best_learned, build_results

RUNS_FILE = "runs.jsonl"
RESULTS_FILE = "results.json"
BOARD_FILE = "leaderboard.md"


def _waves(units: list[Unit], done: dict[str, dict]) -> list[list[Unit]]:
    """The units not yet done, in waves: each unit after the units it depends on."""
    todo = [u for u in units if u.key not in done]
    finished = set(done)
    waves = []
    while todo:
        ready = [u for u in todo if all(d in finished for d in u.deps)]
        if not ready:
            missing = sorted({d for u in todo for d in u.deps} - finished - {u.key for u in todo})
            raise ValueError(f"units depend on units the plan does not have: {missing}")
        waves.append(ready)
        finished |= {u.key for u in ready}
        todo = [u for u in todo if u.key not in finished]
    return waves


def _execute(units: list[Unit], plan: Plan, done: dict[str, dict], append, out: Path, workers: int, bar,
             progress: bool) -> None:
    from scoop_gym.parallel import run_tasks

    from .units import Context, run_unit

    names = {u.key: u.name for u in plan.units + units}
    for wave in _waves(units, done):
        artifacts = [u for u in wave if u.kind == "artifact"]
        others = [u for u in wave if u.kind != "artifact"]

        def context(u: Unit) -> Context:
            return Context(str(out), names, {d: done[d] for d in u.deps if d in done}, plan.protocol,
                           workers=workers, force_dummy=workers > 1, progress=progress)

        for u in artifacts:  # in this process: dataset collection runs its own pool of `workers`
            record = run_unit((u, context(u)))
            done[u.key] = record
            append(record)
        tasks = [(u, context(u)) for u in others]
        for i, record in run_tasks(run_unit, tasks, workers=min(workers, max(1, len(tasks)))):
            done[tasks[i][0].key] = record
            append(record)


def _tick(bar, record: dict) -> None:
    if bar is not None:
        bar.set_postfix_str(f"{record['track']} {record['row']} {record['hand']} {record['engine']}", refresh=False)
        bar.update()


def transfer_units(plan: Plan, done: dict[str, dict]) -> list[Unit]:
    """The units that evaluate the references, and each track's best learned row, on the transfer engines."""
    best = best_learned(plan, done)
    out = []
    for u in plan.units:
        if u.kind == "reference" or (u.kind == "learned" and best.get((u.track, u.hand)) == u.row):
            out += [transfer_unit(u, e) for e in plan.engines[1:]]
    return out


def write_outputs(out: Path, results: dict) -> None:
    """``results.json``, the curve figures and ``leaderboard.md`` (rendered from the JSON as written)."""
    from .curves import plot_png

    atomic_write_json(out / RESULTS_FILE, results)
    figures: dict[str, list[dict]] = {}
    for c in results["curves"]:
        figures.setdefault(c["png"], []).append(c)
    (out / CURVES_DIR).mkdir(exist_ok=True)
    for png, curves in figures.items():
        title = f"{curves[0]['track']} ({curves[0]['hand']}, {curves[0]['engine']}): training success, " \
                f"{curves[0]['window']}-episode means"
        atomic_write_bytes(out / png, plot_png(curves, title))
    stored = json.loads((out / RESULTS_FILE).read_text(encoding="utf-8"))
    atomic_write_text(out / BOARD_FILE, render(stored))


def run_leaderboard(out: str | os.PathLike, quick: bool = False, tracks=None, hands=None, engines=None,
                    workers: int = 1, manifest: str | os.PathLike | None = None, progress: bool = True) -> dict:
    """Run (or resume) the benchmark into ``out``; returns the results (also in ``out/results.json``).

    Args:
        out: the run folder.
        quick: the manifest's quick protocol (tiny budgets, two seeds, a few episodes, MuJoCo alone).
        tracks, hands: names or comma lists (default: all of the manifest's).
        engines: names or a comma list: the first trains and evaluates, the others are transfer columns
            (default: the protocol's).
        workers: units run at once (and the dataset collection's processes).
        manifest: another manifest file.
        progress: show a progress bar over the units.

    Raises:
        ValueError: a bad name or manifest; RunLockedError: another process writes ``out``.
    """
    if int(workers) < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    plan = make_plan(quick, tracks, hands, engines, manifest)
    out = Path(out)
    with exclusive_run(out):
        log = out / RUNS_FILE
        done = {row["key"]: row for row in read_jsonl(log, "key")}
        bar = None
        if progress:
            from tqdm.auto import tqdm

            total = len(plan.units)
            bar = tqdm(total=total, initial=sum(u.key in done for u in plan.units), desc="leaderboard", unit="run")
        try:
            with appender(log, after=lambda row: _tick(bar, row)) as append:
                _execute(plan.units, plan, done, append, out, int(workers), bar, progress)
                transfers = transfer_units(plan, done)
                if bar is not None:
                    bar.total += len(transfers)
                    bar.update(sum(u.key in done for u in transfers))
                _execute(transfers, plan, done, append, out, int(workers), bar, progress)
        finally:
            if bar is not None:
                bar.close()
        results = build_results(plan, without_pauses(done, read_pauses(out)), transfers)
        write_outputs(out, results)
    return results
