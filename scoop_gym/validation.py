"""Validation studies of the simulator itself (not of designs): solver settings and memory.

``solver_agreement`` answers "are outcomes a property of the design or of the integrator?":
the same varied trial list at the chosen settings and at a 4× finer reference (time step / 4,
the same solver iterations per step, the same control rate), compared trial by trial.
``reset_memory`` answers "do long runs leak?": resident memory over thousands of resets that
swap scoops and objects. ``engine_agreement`` answers "do PyBullet and MuJoCo tell the same story?":
the same trials on both engines, compared per (object, scoop) cell and in their conclusions.

``scoop-gym validate`` runs both and prints the figures quoted in docs/results.md.
``rollout_fingerprints`` answers "did a refactor change the physics?": a hash of every
observation, reward and ``info`` of scripted episodes (``scripts/rollout_fingerprint.py``).
"""

from __future__ import annotations

import gc
import hashlib
import itertools
import json
import math
import os
import platform
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scoop_gym.sim import ENGINES
from scoop_gym.sim.settings import PHYSICS_VERSION as PHYSICS_VERSION  # re-exported; it lives with the solver
from scoop_gym.sim.settings import SolverSettings

AGREEMENT_CONDITIONS = {
    "ssg": "none,OS,1A,1B,1C",
    "softhand": "none,2A,2B,2C,2D",
}
AGREEMENT_OBJECTS = "foam_ball,wooden_ball,drink_can,tea_box,coffee_mug,plush_toy,pringles_standing"


def study_outcomes(settings: SolverSettings | None, trials: int = 1, wall_angles=(0.4, 2.0),
                   workers: int | None = None, progress: bool = False, engine: str = "pybullet") -> list:
    """The solver study's trials (:data:`AGREEMENT_CONDITIONS` × :data:`AGREEMENT_OBJECTS` × ``wall_angles`` ×
    ``trials`` seeds) run at ``settings`` on ``engine``, in a fixed order, so that two runs compare trial by
    trial."""
    from scoop_gym.trials import run_trials

    outcomes = []
    for hand, scoops in AGREEMENT_CONDITIONS.items():
        outcomes += run_trials(hand, scoops, AGREEMENT_OBJECTS, trials=trials, seed=0, wall_angles=list(wall_angles),
                               workers=workers, progress=progress, solver=settings, engine=engine)
    return outcomes


def solver_agreement(settings: SolverSettings | None = None, factor: int = 4, trials: int = 1,
                     wall_angles=(0.4, 2.0), workers: int | None = None, progress: bool = False,
                     engine: str = "pybullet") -> dict:
    """Outcome agreement between ``settings`` and a ``factor``-times finer reference, on ``engine``.

    Args:
        settings: the settings under test (default: the env's).
        factor: refinement of the reference (time step / factor, as many physics steps more per control step).
        trials: seeds per (hand, scoop, object, wall angle) condition.
        wall_angles: wall orientations, rad.
        workers: processes.
        progress: show progress bars.

    Returns:
        ``{"settings", "reference", "trials", "agreement", "successes", "reference_successes",
        "seconds", "reference_seconds", "disagreements": [...]}``; agreement is the fraction of
        trials with the same success flag, seconds the wall time of each run.
    """
    settings = settings or SolverSettings()
    reference = settings.refined(factor)
    results, seconds = {}, {}
    for name, solver in (("settings", settings), ("reference", reference)):
        start = time.perf_counter()
        results[name] = study_outcomes(solver, trials, wall_angles, workers, progress, engine)
        seconds[name] = time.perf_counter() - start
    pairs = list(zip(results["settings"], results["reference"], strict=True))
    same = [a.success == b.success for a, b in pairs]
    return {
        "engine": engine, "settings": settings.__dict__, "reference": reference.__dict__, "trials": len(pairs),
        "agreement": float(np.mean(same)),
        "successes": sum(a.success for a, _ in pairs), "reference_successes": sum(b.success for _, b in pairs),
        "seconds": seconds["settings"], "reference_seconds": seconds["reference"],
        "disagreements": [{"hand": a.hand, "scoop": a.scoop, "object": a.object, "seed": a.seed,
                           "wall_angle": a.wall_angle, "success": a.success, "reference_success": b.success}
                          for a, b in pairs if a.success != b.success],
    }


ENGINE_WALL_ANGLES = 4
"""Wall angles per cell of the engine study: evenly spaced in [0, 2π)."""

CELL_TOLERANCE = 0.15
"""The largest gap between the engines' success rates of one (object, scoop) cell that counts as agreeing."""


def engine_agreement(hands=("ssg", "softhand"), objects: str = "training", trials: int = 5,
                     wall_angles: int = ENGINE_WALL_ANGLES, workers: int | None = None, progress: bool = False,
                     log_dir: str | os.PathLike | None = None) -> dict:
    """PyBullet against MuJoCo on the same trials: ``objects`` × every catalog scoop and none × ``wall_angles``
    × ``trials`` seeds per hand, both engines.

    Per (hand, object, scoop) cell: each engine's success rate, their gap and whether it is within
    :data:`CELL_TOLERANCE`. Per hand: the scoops that beat none on each engine (a higher mean success rate over
    the objects) and each object's best scoop on each engine, and whether they are the same.

    Args:
        log_dir: a folder for the trials' resumable logs (one per hand and engine); None runs without logs.

    Returns:
        ``{"cells": [...], "hands": {hand: {...}}, "agreement": fraction of cells within the tolerance,
        "trial_agreement": fraction of trials (same seed, scene and scoop) with the same outcome,
        "angle_consistency": {engine: fraction of (hand, scoop, object, seed) whose outcome is the same at every
        wall angle, or None with one angle}, "seconds": {engine: wall time}}``. The wall angle turns the whole
        scene about the vertical, a symmetry of the physics: where the outcomes repeat across angles, a cell holds
        ``trials`` independent scenes, not ``trials × wall_angles``.
    """
    from scoop_gym.design import CATALOGS, NO_SCOOP_NAME
    from scoop_gym.trials import run_trials

    angles = [2.0 * math.pi * k / wall_angles for k in range(wall_angles)]
    cells, per_hand, seconds, same_trials, n_trials = [], {}, {"pybullet": 0.0, "mujoco": 0.0}, 0, 0
    repeated = {engine: [] for engine in ENGINES}  # per seed: the same outcome at every wall angle
    for hand in hands:
        scoops = ",".join([*CATALOGS[hand], NO_SCOOP_NAME])
        runs = {}
        for engine in ENGINES:
            log = None if log_dir is None else Path(log_dir) / f"{hand}-{engine}.trials.jsonl"
            if log is not None:
                log.parent.mkdir(parents=True, exist_ok=True)
            start = time.perf_counter()
            runs[engine] = run_trials(hand, scoops, objects, trials=trials, seed=0, wall_angles=angles,
                                      workers=workers, progress=progress, log=log, engine=engine)
            seconds[engine] += time.perf_counter() - start
        for engine, outcomes in runs.items():
            repeated[engine] += repeats_across_angles(outcomes)
        pairs = list(zip(runs["pybullet"], runs["mujoco"], strict=True))
        same_trials += sum(a.success == b.success for a, b in pairs)
        n_trials += len(pairs)
        rates: dict[str, dict[tuple[str, str], float]] = {}
        for engine, outcomes in runs.items():
            groups: dict[tuple[str, str], list[bool]] = {}
            for o in outcomes:
                groups.setdefault((o.object, o.scoop), []).append(o.success)
            rates[engine] = {key: float(np.mean(v)) for key, v in groups.items()}
        hand_cells = []
        for (obj, scoop), rate in rates["pybullet"].items():
            other = rates["mujoco"][(obj, scoop)]
            hand_cells.append({"hand": hand, "object": obj, "scoop": scoop, "pybullet": rate, "mujoco": other,
                               "gap": abs(rate - other), "agree": abs(rate - other) <= CELL_TOLERANCE + 1e-12})
        cells += hand_cells
        per_hand[hand] = _engine_conclusions(hand_cells, NO_SCOOP_NAME)
    return {"hands": per_hand, "cells": cells, "agreement": float(np.mean([c["agree"] for c in cells])),
            "trial_agreement": same_trials / n_trials, "tolerance": CELL_TOLERANCE, "trials_per_cell":
            trials * wall_angles, "wall_angles": wall_angles, "seeds_per_cell": trials,
            "angle_consistency": {e: float(np.mean(v)) if wall_angles > 1 else None for e, v in repeated.items()},
            "seconds": seconds}


def repeats_across_angles(outcomes) -> list[bool]:
    """Per (scoop, object, seed) of ``outcomes`` (:class:`~scoop_gym.trials.TrialOutcome`): whether it ended the
    same way at every wall angle it ran at."""
    by_scene: dict[tuple, set] = {}
    for o in outcomes:
        by_scene.setdefault((o.scoop, o.object, o.seed), set()).add(o.success)
    return [len(v) == 1 for v in by_scene.values()]


def _engine_conclusions(cells: list[dict], none: str) -> dict:
    """The conclusions each engine draws from one hand's cells: which scoops beat none, each object's best."""
    out: dict = {"agreement": float(np.mean([c["agree"] for c in cells]))}
    for engine in ENGINES:
        mean = {}
        for c in cells:
            mean.setdefault(c["scoop"], []).append(c[engine])
        mean = {k: float(np.mean(v)) for k, v in mean.items()}
        top = {}
        for c in cells:
            top[c["object"]] = max(top.get(c["object"], 0.0), c[engine])
        best = {obj: sorted(c["scoop"] for c in cells if c["object"] == obj and rate > 0 and c[engine] == rate)
                for obj, rate in top.items()}  # every scoop tied at the top; [] where none succeeds
        out[engine] = {"mean_success": mean,
                       "beat_none": sorted(k for k, v in mean.items() if k != none and v > mean[none]),
                       "best_scoops": best}
    out["same_beat_none"] = out["pybullet"]["beat_none"] == out["mujoco"]["beat_none"]
    pb, mj = out["pybullet"]["best_scoops"], out["mujoco"]["best_scoops"]
    # The same best scoop: a scoop at the top on both engines, or none succeeding on either.
    out["same_best_scoop"] = float(np.mean([(not pb[o] and not mj[o]) or bool(set(pb[o]) & set(mj[o]))
                                            for o in pb]))
    return out


def engine_table(result: dict) -> str:
    """A markdown table of :func:`engine_agreement`'s cells: success rate per engine, one row per object and
    hand, one column pair per scoop."""
    lines = []
    for hand, summary in result["hands"].items():
        cells = [c for c in result["cells"] if c["hand"] == hand]
        scoops = list(dict.fromkeys(c["scoop"] for c in cells))
        objects = list(dict.fromkeys(c["object"] for c in cells))
        by = {(c["object"], c["scoop"]): c for c in cells}
        lines += [f"**{hand}**: {100 * summary['agreement']:.0f} % of cells within "
                  f"{100 * result['tolerance']:.0f} points (PyBullet / MuJoCo success, %)", "",
                  "| object | " + " | ".join(scoops) + " |", "|---|" + "---|" * len(scoops)]
        for obj in objects:
            row = []
            for scoop in scoops:
                c = by[(obj, scoop)]
                mark = "" if c["agree"] else " ✗"
                row.append(f"{100 * c['pybullet']:.0f} / {100 * c['mujoco']:.0f}{mark}")
            lines.append(f"| {obj} | " + " | ".join(row) + " |")
        pb, mj = summary["pybullet"]["mean_success"], summary["mujoco"]["mean_success"]
        means = [f"{100 * pb[s]:.0f} / {100 * mj[s]:.0f}" for s in scoops]
        lines += ["| mean | " + " | ".join(means) + " |", "",
                  f"Scoops that beat none: PyBullet {summary['pybullet']['beat_none']}, MuJoCo "
                  f"{summary['mujoco']['beat_none']}; the same best scoop on "
                  f"{100 * summary['same_best_scoop']:.0f} % of objects.", ""]
    differ = _cells_that_differ(result)
    if differ is not None:
        lines += [f"Cells whose two rates differ (Fisher's exact test, two-sided, p < 0.05, "
                  f"{result['trials_per_cell']} trials a cell): {differ[0]} of {differ[1]}.", ""]
    return "\n".join(lines)


def _cells_that_differ(result: dict) -> tuple[int, int] | None:
    """How many cells' engine rates differ by Fisher's exact test, of all cells; None without one trial count per
    cell (files from before ``trials_per_cell``)."""
    from scoop_gym.stats import rates_differ

    n = result.get("trials_per_cell")
    if not n:
        return None
    cells = result["cells"]
    return sum(rates_differ(round(c["pybullet"] * n), round(c["mujoco"] * n), n) for c in cells), len(cells)


def engine_plot(result: dict) -> bytes:
    """PNG: each cell's MuJoCo success rate against PyBullet's, per hand, with the tolerance band."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    hands = list(result["hands"])
    fig = Figure(figsize=(4.5 * len(hands), 4.2))
    FigureCanvasAgg(fig)
    for i, hand in enumerate(hands):
        ax = fig.add_subplot(1, len(hands), i + 1)
        cells = [c for c in result["cells"] if c["hand"] == hand]
        band = result["tolerance"]
        ax.fill_between([0, 1], [-band, 1 - band], [band, 1 + band], color="0.9", label=f"±{100 * band:.0f} points")
        ax.plot([0, 1], [0, 1], color="0.6", lw=0.8)
        for agree, color in ((True, "tab:blue"), (False, "tab:red")):
            pts = [c for c in cells if c["agree"] == agree]
            ax.scatter([c["pybullet"] for c in pts], [c["mujoco"] for c in pts], s=18, color=color, alpha=0.7,
                       label="within" if agree else "outside")
        ax.set_xlim(-0.05, 1.05)
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel("PyBullet success rate")
        ax.set_ylabel("MuJoCo success rate")
        ax.set_title(f"{hand}: {100 * result['hands'][hand]['agreement']:.0f} % of cells agree")
        ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def reset_memory(resets: int = 2000, hand: str = "ssg", warmup: int = 100) -> dict:
    """Resident memory of one env over ``resets`` resets that cycle scoops and objects.

    Returns:
        ``{"resets", "rss_start_mb", "rss_end_mb", "growth_percent", "samples_mb"}``; the start is
        taken after ``warmup`` resets (allocator and mesh caches warm).
    """
    import psutil

    from scoop_gym.design import CATALOGS
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    proc = psutil.Process()
    scoops = itertools.cycle([*CATALOGS[hand].values(), None])
    objects = itertools.cycle(["drink_can", "tea_box", "wooden_ball", "coffee_mug", "plush_toy"])
    env = ScoopGraspEnv(hand=hand, object="drink_can")
    samples = []
    try:
        for i in range(warmup + resets):
            env.reset(seed=i, options={"scoop": next(scoops), "object": next(objects)})
            if i == warmup - 1:
                gc.collect()
                start = proc.memory_info().rss
            if i >= warmup and (i - warmup) % max(1, resets // 10) == 0:
                samples.append(proc.memory_info().rss / 2**20)
        gc.collect()
        end = proc.memory_info().rss
    finally:
        env.close()
    return {"resets": resets, "hand": hand, "rss_start_mb": start / 2**20, "rss_end_mb": end / 2**20,
            "growth_percent": 100.0 * (end - start) / start, "samples_mb": samples}


FINGERPRINT_SCOOPS = {"ssg": ("OS", "1A", "1B", "1C", None), "softhand": ("2A", "2B", "2C", "2D", None)}
FINGERPRINT_OBJECTS = ("tea_box", "coffee_mug", "plush_toy", "drink_can", "foam_ball")


def fingerprint_cases(seeds_per_object: int = 2) -> list[tuple[str, str | None, str, int]]:
    """``(hand, scoop, object, seed)`` of the fingerprinted episodes: both hands, every catalog scoop and none,
    five training objects, ``seeds_per_object`` seeds each (random wall angles)."""
    return [(hand, scoop, obj, 100 * i + k) for hand, scoops in FINGERPRINT_SCOOPS.items() for scoop in scoops
            for i, obj in enumerate(FINGERPRINT_OBJECTS) for k in range(seeds_per_object)]


def fingerprint_key(hand: str, scoop: str | None, obj: str, seed: int) -> str:
    return f"{hand}/{scoop}/{obj}/{seed}"


def rollout_fingerprints(cases=None, solver: SolverSettings | None = None, engine: str = "pybullet") -> dict[str, list]:
    """Run scripted episodes and hash each one.

    Args:
        cases: ``(hand, scoop, object, seed)`` tuples (default :func:`fingerprint_cases`).
        solver: physics settings (default: the env's).
        engine: the physics engine (default PyBullet's; a file records its own, see :func:`determinism_check`).

    Returns:
        ``"hand/scoop/object/seed" -> [hash, control steps, is_success, failure_reason]``. Equal hashes mean
        bit-identical observations, rewards and ``info`` at every step. They are reproducible on one machine, not
        across machines (BLAS kernels and PyBullet builds round differently).
    """
    from scoop_gym.control.scripted import ScoopGraspController
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv
    from scoop_gym.rollout import run_episode

    cases = fingerprint_cases() if cases is None else list(cases)
    envs: dict[str, ScoopGraspEnv] = {}
    out: dict[str, list] = {}
    try:
        for hand, scoop, obj, seed in cases:
            env = envs.get(hand) or envs.setdefault(hand, ScoopGraspEnv(hand=hand, object=obj, solver=solver,
                                                                        engine=engine))
            obs, info = env.reset(seed=seed, options={"scoop": scoop, "object": obj, "wall_angle": None})
            controller = ScoopGraspController(env.control_dt)
            digest = hashlib.sha256(obs.tobytes())

            def record(steps, action, obs, reward, info, digest=digest):
                digest.update(obs.tobytes())
                digest.update(np.float64(reward).tobytes())
                digest.update(json.dumps(info, sort_keys=True, default=str).encode())

            end = run_episode(env, controller, start=(obs, info), on_step=record)
            out[fingerprint_key(hand, scoop, obj, seed)] = [digest.hexdigest()[:16], end.steps,
                                                            end.info["is_success"], end.info["failure_reason"]]
    finally:
        for env in envs.values():
            env.close()
    return out


def fingerprint_machine() -> dict:
    """What fingerprints depend on besides the code: CPU model and microarchitecture, Python, the exact
    dependency set, and the kernels numpy's BLAS runs.

    ``cpu`` is the model name with its family and model numbers (:func:`scoop_gym.bench.cpu_info`): two
    machines both named "AMD EPYC" rounded the same rollouts differently. ``dependencies`` is
    :func:`scoop_gym.provenance.dependency_set_id` (numpy's and PyBullet's builds among them); installed from
    the lock, it is the lock's identity. ``blas`` is :func:`blas_kernels`: on one machine and one install,
    OpenBLAS picks its kernels from the CPU unless ``OPENBLAS_CORETYPE`` names them, and the two round
    differently (this machine's shells set Haswell, a bare environment gets SkylakeX: the same rollouts, other
    bits).
    """
    from scoop_gym import provenance
    from scoop_gym.bench import cpu_info

    name, arch = cpu_info()
    cpu = name if arch is None else f"{name} ({arch})"
    return {"cpu": cpu, "python": platform.python_version(), "dependencies": provenance.dependency_set_id(),
            "blas": blas_kernels()}


def blas_kernels() -> str | None:
    """numpy's BLAS library and the kernel architecture it runs (``"openblas Haswell"``), from threadpoolctl;
    None where it cannot tell."""
    try:
        import numpy  # noqa: F401  (loads the BLAS that threadpoolctl inspects)
        from threadpoolctl import threadpool_info
    except ImportError:
        return None
    for lib in threadpool_info():
        if lib.get("user_api") == "blas":
            return f"{lib.get('internal_api')} {lib.get('architecture')}"
    return None


FINGERPRINT_TOLERANCE = {"outcome_mismatch_share": 0.10, "step_slack": 3, "within_slack_share": 0.75}
"""How far rollouts on another machine or dependency set may drift from recorded fingerprints.

Elsewhere than where they were recorded, rollouts are not bit-identical (BLAS kernels, compilers and library
releases round differently) and chaotic contact dynamics let a few episodes diverge. A physics change moves
many: physics version 1 against version 2 keeps 18 of the 20 tested outcomes but only 3 step counts within
3 steps (median difference 9), which these bounds reject.

- ``outcome_mismatch_share``: at most this share of episodes may change success or failure reason;
- ``within_slack_share`` of the episodes must end within ``step_slack`` control steps of the recorded count.
"""


@dataclass(frozen=True)
class FingerprintDrift:
    """How rollouts compare with recorded fingerprints (:func:`fingerprint_drift`)."""

    episodes: int
    identical: int  # same hash, steps and outcome: bit-identical rollouts
    outcome_changed: tuple[str, ...]  # keys whose success or failure reason changed
    step_differences: dict  # key -> control steps now minus recorded, where nonzero

    @property
    def within_tolerance(self) -> bool:
        """Whether the drift stays inside :data:`FINGERPRINT_TOLERANCE`."""
        tol = FINGERPRINT_TOLERANCE
        within = self.episodes - sum(abs(d) > tol["step_slack"] for d in self.step_differences.values())
        return (len(self.outcome_changed) <= tol["outcome_mismatch_share"] * self.episodes
                and within >= tol["within_slack_share"] * self.episodes)

    def summary(self) -> str:
        """One line for a report: identical episodes, changed outcomes, step differences."""
        steps = ", ".join(f"{k} {d:+d}" for k, d in sorted(self.step_differences.items()))
        return (f"{self.identical} of {self.episodes} episodes bit-identical; {len(self.outcome_changed)} changed "
                f"outcome{' (' + ', '.join(self.outcome_changed) + ')' if self.outcome_changed else ''}; "
                f"step differences: {steps or 'none'}")


def fingerprint_drift(now: dict[str, list], recorded: dict[str, list]) -> FingerprintDrift:
    """Compare fingerprints ``now`` with ``recorded`` (both from :func:`rollout_fingerprints`) on ``now``'s keys.

    Raises:
        KeyError: ``now`` has an episode that ``recorded`` lacks.
    """
    changed = tuple(k for k in now if tuple(now[k][2:4]) != tuple(recorded[k][2:4]))
    steps = {k: now[k][1] - recorded[k][1] for k in now if now[k][1] != recorded[k][1]}
    return FingerprintDrift(len(now), sum(list(now[k]) == list(recorded[k]) for k in now), changed, steps)


RECORDED_FINGERPRINTS = Path(__file__).resolve().parents[1] / "docs" / "fingerprints" / "rollouts.json"
"""The fingerprints of the current physics in a source checkout (docs/ is not part of a wheel)."""


def determinism_check(recorded: str | os.PathLike = RECORDED_FINGERPRINTS, cases=None,
                      solver: SolverSettings | None = None) -> dict:
    """Replay recorded fingerprinted episodes here and say how they compare.

    Where the fingerprints were recorded (same CPU, Python and dependency set) the replay must be
    bit-identical; elsewhere it must stay within :data:`FINGERPRINT_TOLERANCE`.

    Args:
        recorded: a file written by ``scripts/rollout_fingerprint.py``.
        cases: ``(hand, scoop, object, seed)`` to replay (default: every recorded episode).
        solver: physics settings (default: the env's; pass ``PHYSICS_V1`` for version-1 fingerprints).

    Returns:
        ``{"recorded_on", "here", "same_machine", "lock_drift", "drift" (a FingerprintDrift), "passed"}``.

    Raises:
        OSError: ``recorded`` cannot be read.
    """
    from scoop_gym import provenance

    with open(recorded, encoding="utf-8") as fh:
        stored = json.load(fh)
    if cases is None:
        cases = [(h, None if s == "None" else s, o, int(seed))
                 for h, s, o, seed in (k.split("/") for k in stored["episodes"])]
    # A file records the engine it was taken on (files from before the MuJoCo engine: PyBullet).
    now = rollout_fingerprints(cases, solver=solver, engine=stored.get("engine", "pybullet"))
    drift = fingerprint_drift(now, stored["episodes"])
    here = fingerprint_machine()
    same = stored["machine"] == here
    try:
        lock_drift = provenance.lock_drift()
    except OSError:
        lock_drift = None  # no lock at hand (a wheel install)
    passed = drift.identical == drift.episodes if same else drift.within_tolerance
    return {"recorded_on": stored["machine"], "here": here, "same_machine": same, "lock_drift": lock_drift,
            "drift": drift, "passed": passed}

