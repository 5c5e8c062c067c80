"""Many trials at once: serially, in a process pool or on Ray, with a progress bar; trial ``k`` of a condition is
seeded ``seed + k`` whatever the pool size or backend (:mod:`scoop_gym.parallel`)."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

from scoop_gym.jsonl import appender
from scoop_gym.parallel import check_backend, run_tasks
from scoop_gym.sim import DEFAULT_ENGINE, check_engine
from scoop_gym.trials import run as _run  # looked up per call: tests patch run.run_one
from scoop_gym.trials.log import read_log
from scoop_gym.trials.spec import TrialOutcome, TrialSpec


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _chunk_size(trials: int, workers: int, backend: str) -> int:
    """Trials per pool or Ray task.

    Pool: up to 8, while every worker still gets about 4 tasks. Ray: 1, since a Ray task costs
    about 1.5 ms (2,000 no-op tasks on 2 cores) against ~300 ms for a trial, 40 trials took the
    same time with 1, 5 or 8 per task, and with one trial per task a dead worker costs one
    trial and a cluster's size (unknown here when joining one) does not matter.
    """
    if backend == "ray":
        return 1
    return max(1, min(8, trials // (workers * 4)))


def run_specs(specs: Sequence[TrialSpec], workers: int | None = None, progress: bool = False,
              desc: str = "trials", on_result=None, backend: str = "process",
              address: str | None = None) -> list[TrialOutcome]:
    """Run trial specs on ``workers`` processes or as Ray tasks; outcomes in ``specs`` order.

    Args:
        specs: the trials.
        workers: processes, or the CPUs of a local Ray instance (None: all cores).
        progress: show a progress bar.
        desc: the progress bar's label.
        on_result: ``on_result(spec, outcome)`` is called once per trial, as its outcome comes
            back (in the order trials finish, which is ``specs`` order when run serially).
        backend: ``"process"`` (a local process pool) or ``"ray"`` (one Ray task per trial); the
            outcomes are the same, and on both the trials of a worker that dies are run again.
        address: with ``backend="ray"``, the cluster to join (``"auto"``, ``"ray://host:10001"``);
            None starts a local Ray instance with ``workers`` CPUs (or uses the one this process
            has initialized).
    """
    workers = default_workers() if workers is None else int(workers)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    check_backend(backend)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(specs), desc=desc, unit="trial")
    results: list = [None] * len(specs)
    try:
        for i, outcome in run_tasks(_run.run_one, specs, workers, backend, address,
                                    chunk=_chunk_size(len(specs), workers, backend)):
            results[i] = outcome
            if on_result:
                on_result(specs[i], outcome)
            if bar:
                bar.update()
    finally:
        if bar:
            bar.close()
    return results


def run_trials(hand: str, scoops, objects, trials: int = 10, seed: int = 0, wall_angles=None,
               gap: float | None = None, workers: int | None = 1, progress: bool = False,
               randomize: bool = True, solver=None, log: str | os.PathLike | None = None,
               object_yaw: float | None = None, backend: str = "process",
               address: str | None = None, engine: str = DEFAULT_ENGINE) -> list[TrialOutcome]:
    """Run ``trials`` scripted scoop grasps per (scoop, object[, wall angle]).

    Args:
        hand: ``"ssg"`` or ``"softhand"``, or a ``HandSpec`` variant of one.
        scoops: what ``resolve_scoop_list`` accepts (``"1A,OS,none"``, a catalog JSON path) or a
            list of ``(name, ScoopDesign | None)`` pairs.
        objects: what ``resolve_objects`` accepts (a set or object name, YAML path, list).
        trials: trials per condition.
        seed: base seed; trial ``k`` of a condition uses ``seed + k``.
        wall_angles: None (drawn per trial), one angle, or a list of angles (rad): each angle is
            its own condition with ``trials`` trials.
        gap: object-to-wall distance, m (None: randomized).
        workers: processes (None: all cores).
        progress: show a progress bar.
        randomize: randomize pose, friction and mass (or the ``Randomization`` to draw from).
        solver: :class:`scoop_gym.sim.settings.SolverSettings` or None.
        log: a JSONL file of finished trials. Each trial is appended (and synced) as it ends;
            trials already in the file are not run again, so a killed run resumes where it
            stopped without losing or repeating a trial.
        object_yaw: the object's world yaw, rad (None: it faces the wall); see ``ScoopGraspEnv``.
        backend: ``"process"`` or ``"ray"`` (same outcomes; a dead worker's trials are run again).
        address: with ``backend="ray"``, the cluster to join (``"auto"``, ``"ray://host:10001"``);
            None starts a local Ray instance with ``workers`` CPUs.
        engine: ``"pybullet"`` (default) or ``"mujoco"``; logged trials of one engine never stand in for the
            other's.

    Returns:
        One :class:`TrialOutcome` per trial, ordered by scoop, object, angle, trial.
    """
    from scoop_gym.design import resolve_scoop_list
    from scoop_gym.hands import HandSpec, get_hand
    from scoop_gym.objects import resolve_objects

    spec = get_hand(hand)
    hand = spec if isinstance(hand, HandSpec) else spec.name  # a variant stays one; a name is made canonical
    engine = check_engine(engine)
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    scoop_list = resolve_scoop_list(spec.name, scoops) if isinstance(scoops, str) else list(scoops)
    object_list = resolve_objects(objects)
    if wall_angles is None or isinstance(wall_angles, (int, float)):
        angle_list = [wall_angles]
    else:
        angle_list = [float(a) for a in wall_angles]
    for a in angle_list:
        if a is not None and not math.isfinite(a):
            raise ValueError(f"wall angles must be finite, got {a}")
    specs = [TrialSpec(hand, name, design, obj, seed + k, angle, gap, randomize, solver, object_yaw, engine=engine)
             for name, design in scoop_list for obj in object_list for angle in angle_list
             for k in range(trials)]
    run = {"workers": workers, "progress": progress, "desc": f"{spec.name} trials", "backend": backend,
           "address": address}
    if log is None:
        return run_specs(specs, **run)
    return run_logged(specs, log, **run)


def run_logged(specs: Sequence[TrialSpec], log: str | os.PathLike, workers: int | None = 1,
               progress: bool = False, desc: str = "trials", backend: str = "process",
               address: str | None = None) -> list[TrialOutcome]:
    """``run_specs`` with a resumable JSONL log: trials already in ``log`` are not run again.

    Each finished trial is appended (flushed and fsynced) as it ends, so a killed run resumes
    where it stopped without losing or repeating a trial; trials retried after their worker
    died (either backend) are logged once, when the retry returns. Returns outcomes in ``specs`` order.
    """
    done = read_log(log)
    todo = [s for s in specs if s.key() not in done]
    with appender(log) as append:
        def record(spec: TrialSpec, outcome: TrialOutcome) -> None:
            append({"key": spec.key(), "outcome": outcome.to_dict()})
            done[spec.key()] = outcome

        run_specs(todo, workers=workers, progress=progress, desc=desc, on_result=record, backend=backend,
                  address=address)
    return [done[s.key()] for s in specs]
