"""Run scoop grasp trials with the reference controller, serially, in a process pool or on Ray.

Each trial is one ``ScoopGrasp-v0`` episode driven by
:class:`~scoop_gym.control.scripted.ScoopGraspController`. Trial ``k`` of a condition is
seeded ``seed + k`` whatever the pool size or backend, so results do not depend on
``workers`` or ``backend`` (:mod:`scoop_gym.parallel`).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections import Counter
from collections.abc import Sequence
from dataclasses import MISSING, asdict, dataclass, fields

from scoop_gym.design import ScoopDesign
from scoop_gym.jsonl import appender, read_jsonl
from scoop_gym.objects import ObjectSpec
from scoop_gym.parallel import check_backend, run_tasks
from scoop_gym.provenance import result_stamp
from scoop_gym.rollout import run_episode
from scoop_gym.sim import DEFAULT_ENGINE, check_engine


@dataclass(frozen=True)
class TrialOutcome:
    """The result of one trial."""

    hand: str
    scoop: str
    object: str
    seed: int
    wall_angle: float
    gap: float
    success: bool
    failure_reason: str | None
    steps: int
    final_phase: str
    engine: str = DEFAULT_ENGINE

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class TrialSpec:
    """One trial to run (picklable, sent to pool workers)."""

    hand: str
    scoop_name: str
    scoop: ScoopDesign | None
    obj: ObjectSpec
    seed: int
    wall_angle: float | None
    gap: float | None
    randomize: bool = True
    solver: object = None
    object_yaw: float | None = None  # None: the object faces the wall (ScoopGraspEnv's object_yaw)
    hand_pose: object = None  # a HandPose: grasp from that pose (PoseGraspController) instead of the scoop grasp
    engine: str = DEFAULT_ENGINE  # "pybullet" or "mujoco" (scoop_gym.sim.ENGINES)

    def key(self) -> str:
        """Identifies the trial in a resumable log: everything its outcome depends on."""
        design = None if self.scoop is None else self.scoop.to_dict()
        fields = [self.hand, self.scoop_name, design, self.obj.to_dict(), self.seed, self.wall_angle,
                  self.gap, self.randomize, None if self.solver is None else vars(self.solver)]
        if self.object_yaw is not None:  # appended only when set: keys of older logs stay valid
            fields.append(self.object_yaw)
        if self.hand_pose is not None:
            fields.append(self.hand_pose.to_dict())
        if self.engine != DEFAULT_ENGINE:  # appended only for MuJoCo: PyBullet keys of older logs stay valid
            fields.append(self.engine)
        # Physics version and dependency set (and the MuJoCo port's version): logs of other physics or other
        # releases run again, never reused.
        fields.append(result_stamp(self.engine))
        text = json.dumps(fields, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:20]


_WORKER_ENVS: dict = {}


def _env_for(hand: str, solver, randomize: bool, wall_contact: bool = True, engine: str = DEFAULT_ENGINE):
    """One env per (hand, solver, randomize, wall-contact rule, engine) per process, reused across trials via
    reset options."""
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
    from scoop_gym.scene.task import SuccessCriteria

    key = (hand, solver, randomize, wall_contact, engine)
    env = _WORKER_ENVS.get(key)
    if env is None:
        env = ScoopGraspEnv(hand=hand, scoop=None, randomize=randomize, solver=solver,
                            criteria=SuccessCriteria(require_wall_contact=wall_contact), engine=engine)
        _WORKER_ENVS[key] = env
    return env


def run_one(spec: TrialSpec) -> TrialOutcome:
    """Run one trial in this process."""
    from scoop_gym.control.scripted import ScoopGraspController

    pose = spec.hand_pose
    env = _env_for(spec.hand, spec.solver, spec.randomize, wall_contact=pose is None, engine=spec.engine)
    obs, info = env.reset(seed=spec.seed, options={"scoop": spec.scoop, "object": spec.obj,
                                                   "wall_angle": spec.wall_angle, "gap": spec.gap,
                                                   "object_yaw": spec.object_yaw,
                                                   "hand_yaw": 0.0 if pose is None else pose.yaw})
    if pose is None:
        controller = ScoopGraspController(env.control_dt)
    else:
        from scoop_gym.control.pose_grasp import PoseGraspController, wall_clearance

        layout = env.layout
        center_w = layout.to_wall(layout.object_position)
        if wall_clearance(env.hand_spec, pose, center_w, layout.object_height) < 0.0:
            # The pose puts the open hand into the wall in this scene: not a pose the arm could take.
            return TrialOutcome(spec.hand, spec.scoop_name, spec.obj.name, spec.seed, float(info["wall_angle"]),
                                float(info["gap"]), False, "hand_in_wall", 0, info["phase"], spec.engine)
        controller = PoseGraspController(env.control_dt, pose.target_w(center_w, layout.object_height))
    end = run_episode(env, controller, start=(obs, info))
    info = end.info
    return TrialOutcome(spec.hand, spec.scoop_name, spec.obj.name, spec.seed, float(info["wall_angle"]),
                        float(info["gap"]), end.success, info["failure_reason"], end.steps, info["phase"],
                        spec.engine)


def pair_success_rate(hand: str, design: ScoopDesign | None, obj: ObjectSpec, wall_angle: float,
                      trials: int = 3, seed: int = 0, engine: str = DEFAULT_ENGINE) -> float:
    """Success rate of ``trials`` scripted trials (seeds ``seed + k``) on an object–wall pair, in this process.

    The pair is replayed as the design run defines it: object yaw 0, wall at ``wall_angle``
    (rad) in the object's frame, the env's usual randomization, on ``engine``.
    """
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    wins = sum(run_one(TrialSpec(hand, "candidate", design, obj, seed + k, float(wall_angle), None,
                                 object_yaw=0.0, engine=engine)).success for k in range(trials))
    return wins / trials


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
        for i, outcome in run_tasks(run_one, specs, workers, backend, address,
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


def parse_wall_angles(text: str | None) -> list[float] | None:
    """Wall angles from text, as ``scoop-gym evaluate --wall-angles`` takes them (``run_trials``'s ``wall_angles``).

    Args:
        text: ``None`` (angles drawn per trial); an integer ``K`` (``K`` evenly spaced angles
            ``2πk/K``, k = 0..K-1, in [0, 2π)); or a comma list of angles in rad (``"0,0.8,1.6"``;
            one number with a decimal point, ``"0.8"``, is a single angle).

    Raises:
        ValueError: Not a positive integer or a list of finite numbers.
    """
    if text is None:
        return None
    tokens = [t.strip() for t in str(text).split(",") if t.strip()]
    if not tokens:
        raise ValueError(f"wall angles: expected an integer count or a comma list of radians, got {text!r}")
    if len(tokens) == 1 and tokens[0].lstrip("+").isdigit():
        k = int(tokens[0])
        if k < 1:
            raise ValueError(f"wall angles: the number of angles must be >= 1, got {k}")
        return [2.0 * math.pi * i / k for i in range(k)]
    angles = []
    for tok in tokens:
        try:
            a = float(tok)
        except ValueError:
            raise ValueError(f"wall angles: {tok!r} is not a number (radians)") from None
        if not math.isfinite(a):
            raise ValueError(f"wall angles: angles must be finite, got {tok!r}")
        angles.append(a)
    return angles


def run_trials(hand: str, scoops, objects, trials: int = 10, seed: int = 0, wall_angles=None,
               gap: float | None = None, workers: int | None = 1, progress: bool = False,
               randomize: bool = True, solver=None, log: str | os.PathLike | None = None,
               object_yaw: float | None = None, backend: str = "process",
               address: str | None = None, engine: str = DEFAULT_ENGINE) -> list[TrialOutcome]:
    """Run ``trials`` scripted scoop grasps per (scoop, object[, wall angle]).

    Args:
        hand: ``"ssg"`` or ``"softhand"``.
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
        randomize: randomize pose, friction and mass.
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
    from scoop_gym.hands import get_hand
    from scoop_gym.objects import resolve_objects

    hand = get_hand(hand).name
    engine = check_engine(engine)
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    scoop_list = resolve_scoop_list(hand, scoops) if isinstance(scoops, str) else list(scoops)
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
    run = {"workers": workers, "progress": progress, "desc": f"{hand} trials", "backend": backend,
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


def wilson_interval(successes: float, trials: int, z: float = 1.96) -> tuple[float, float]:
    """Wilson score interval (95 % for the default ``z``) of a success rate ``successes / trials``.

    SciPy's ``binomtest(k, n).proportion_ci(method="wilson")`` (no continuity correction) at the confidence level
    ``erf(z / sqrt(2))`` of ``z`` (0.9500042 for the 1.96 of the published tables). ``(0, 1)`` for no trials.
    ``successes`` may be a float holding a whole number (a measured rate times its trials); a fraction of a trial
    raises ``ValueError``, as do ``successes`` outside ``[0, trials]`` and a negative or fractional ``trials``.
    """
    from scipy.stats import binomtest  # scipy.stats takes ~0.3 s to import: only where an interval is wanted

    if trials != int(trials) or trials < 0:
        raise ValueError(f"trials must be a whole number >= 0, got {trials!r}")
    if trials == 0:
        return (0.0, 1.0)
    k = round(successes)
    if not abs(successes - k) <= 1e-9 * trials:  # round-off of a rate times its trials, e.g. 3 * (2 / 3)
        raise ValueError(f"successes must be a whole number of trials, got {successes!r}")
    ci = binomtest(int(k), int(trials)).proportion_ci(confidence_level=math.erf(z / math.sqrt(2)), method="wilson")
    return (float(ci.low), float(ci.high))


def summarize(outcomes: Sequence[TrialOutcome]) -> list[dict]:
    """JSON rows ``{hand, scoop, object, trials, successes, success_rate, failures, mean_steps, engine}`` per
    condition (and engine)."""
    groups: dict[tuple, list[TrialOutcome]] = {}
    for o in outcomes:
        groups.setdefault((o.hand, o.scoop, o.object, o.engine), []).append(o)
    rows = []
    for (hand, scoop, obj, engine), group in groups.items():
        successes = sum(o.success for o in group)
        failures = Counter(o.failure_reason for o in group if not o.success)
        rows.append({"hand": hand, "scoop": scoop, "object": obj, "trials": len(group), "successes": successes,
                     "success_rate": successes / len(group), "failures": dict(sorted(failures.items())),
                     "mean_steps": sum(o.steps for o in group) / len(group), "engine": engine})
    return rows


def _short(name: str, width: int) -> str:
    return name if len(name) <= width else name[: width - 1] + "~"


def format_table(rows: Sequence[dict]) -> str:
    """Success rates as a scoop × object table plus a per-scoop mean (rows of :func:`summarize`).

    Several hands in ``rows`` give one block per hand.
    """
    blocks = []
    hands = list(dict.fromkeys(r["hand"] for r in rows))
    for hand in hands:
        hand_rows = [r for r in rows if r["hand"] == hand]
        scoops = list(dict.fromkeys(r["scoop"] for r in hand_rows))
        objects = list(dict.fromkeys(r["object"] for r in hand_rows))
        rate = {(r["scoop"], r["object"]): r["success_rate"] for r in hand_rows}
        counts = {(r["scoop"], r["object"]): (r["successes"], r["trials"]) for r in hand_rows}
        col = max(5, min(12, max(len(o) for o in objects)))
        first = max(len(hand), *(len(s) for s in scoops))
        names = " ".join(f"{_short(o, col):>{col}}" for o in objects)
        header = f"{hand:<{first}} {names} {'mean':>{col}}"
        lines = [header, "-" * len(header)]
        for s in scoops:
            cells = [f"{rate[(s, o)]:>{col}.0%}" if (s, o) in rate else f"{'-':>{col}}" for o in objects]
            ok = sum(counts[(s, o)][0] for o in objects if (s, o) in counts)
            total = sum(counts[(s, o)][1] for o in objects if (s, o) in counts)
            mean = ok / total if total else float("nan")
            lines.append(f"{s:<{first}} " + " ".join(cells) + f" {mean:>{col}.0%}")
        blocks.append("\n".join(lines))
    return "\n\n".join(blocks)
