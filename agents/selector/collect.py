"""Collect the selector's training data: a voxel grid per scene, every scoop's success rate on it.

An entry is one scene: an object, a wall direction γc and an object yaw ψ (both uniform in
[0, 2π), so the wall meets every side of the object), and a seed. Its grid is what the depth
camera sees of the seed's scene (``ScoopGraspEnv(obs_mode="voxel")``). Its label for scoop
``j`` is the success rate of ``trials`` scripted trials with that scoop, seeded ``seed + t``:
trial 0 is the very scene of the grid, the others redraw the env's small randomization (yaw
±10°, shift ±5 mm, gap, friction, mass) around the same γc and ψ. Every scoop meets the same
scenes. Augmented copies re-voxelize the scene's points turned by up to ±5° about the vertical
and shifted by up to ±1 cm along the wall (labels shared), as the source augmented its clouds.

Entries are measured in a process pool or as Ray tasks (:mod:`scoop_gym.parallel`; an entry
whose worker dies is measured again and written once) and appended to ``OUT/entries.jsonl``
as they finish; re-running the same command resumes (``OUT/dataset.json`` keeps the settings
and a resume with other settings is refused). Format: :mod:`scoop_gym.agents.selector.data`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from scoop_gym.design import ScoopDesign, resolve_scoop_list
from scoop_gym.jsonl import appender, pin_settings
from scoop_gym.objects import ObjectSpec, resolve_objects
from scoop_gym.parallel import check_backend, run_tasks
from scoop_gym.perception import GRID_EXTENT, GRID_SIZE, voxelize
from scoop_gym.provenance import LEGACY_STAMP, result_stamp
from scoop_gym.trials import TrialSpec, run_one

from ..design.runner import SEED_SCHEME, name_entropy
from .data import ENTRIES_FILE, SETTINGS_FILE, pack_grid, read_entries

AUGMENT_YAW = math.radians(5.0)  # rad, half-range of the augmentation's turn about the vertical
AUGMENT_SHIFT = 0.01  # m, half-range of its shift along the wall (grid y)


@dataclass(frozen=True)
class CollectSettings:
    """Everything an entry depends on (stored in ``dataset.json``)."""

    hand: str
    scoops: str
    objects: str = "training"
    entries_per_object: int = 10
    trials: int = 3
    augment: int = 2
    seed: int = 0
    engine: str = "pybullet"  # the physics engine of the camera's scene and the trials (scoop_gym.sim.ENGINES)

    def check(self) -> None:
        for name in ("entries_per_object", "trials"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.augment < 0:
            raise ValueError(f"augment must be >= 0, got {self.augment}")


@dataclass(frozen=True)
class Entry:
    """One scene to measure."""

    key: str
    obj: ObjectSpec
    wall_angle: float
    object_yaw: float
    seed: int


def make_entries(objects: Sequence[ObjectSpec], per_object: int, seed: int) -> list[Entry]:
    """``per_object`` scenes per object; draws depend only on the seed and the object's name."""
    entries = []
    for obj in objects:
        rng = np.random.default_rng(np.random.SeedSequence([seed, name_entropy(obj.name), 1]))
        for k in range(per_object):
            wall, yaw = rng.uniform(0.0, 2 * math.pi, 2)
            entries.append(Entry(f"{obj.name}#{k}", obj, float(wall), float(yaw), int(rng.integers(2**31))))
    return entries


_WORKER_ENV: dict = {}


def _voxel_env(hand: str, engine: str = "pybullet"):
    from scoop_gym.envs.scoop_grasp import ScoopGraspEnv

    if (hand, engine) not in _WORKER_ENV:
        _WORKER_ENV[(hand, engine)] = ScoopGraspEnv(hand=hand, scoop=None, obs_mode="voxel", engine=engine)
    return _WORKER_ENV[(hand, engine)]


def augmented_grids(view, count: int, rng: np.random.Generator) -> list[np.ndarray]:
    """``count`` copies of a view's grid from its points turned about the vertical and shifted along the wall."""
    points = np.vstack([view.object_points, view.wall_points])
    origin, R = view.grid_origin, view.grid_rotation
    grids = []
    for _ in range(count):
        a = rng.uniform(-AUGMENT_YAW, AUGMENT_YAW)
        turn = np.array([[math.cos(a), -math.sin(a), 0.0], [math.sin(a), math.cos(a), 0.0], [0.0, 0.0, 1.0]])
        local = (points - origin) @ R  # grid coordinates
        local = local @ turn.T + np.array([0.0, rng.uniform(-AUGMENT_SHIFT, AUGMENT_SHIFT), 0.0])
        grids.append(voxelize(origin + local @ R.T, origin, R, GRID_SIZE, GRID_EXTENT))
    return grids


def measure_entry(settings: CollectSettings, scoops: list[tuple[str, ScoopDesign | None]], entry: Entry) -> dict:
    """The entry's grids and every scoop's successes: one ``entries.jsonl`` row."""
    env = _voxel_env(settings.hand, settings.engine)
    env.reset(seed=entry.seed, options={"object": entry.obj, "wall_angle": entry.wall_angle,
                                        "object_yaw": entry.object_yaw, "scoop": None})
    view = env.last_view
    rng = np.random.default_rng(np.random.SeedSequence([entry.seed, 99]))
    grids = [view.grid, *augmented_grids(view, settings.augment, rng)]
    successes = []
    for name, design in scoops:
        wins = 0
        for t in range(settings.trials):
            spec = TrialSpec(settings.hand, name, design, entry.obj, entry.seed + t, entry.wall_angle, None,
                             object_yaw=entry.object_yaw, engine=settings.engine)
            wins += run_one(spec).success
        successes.append(wins)
    return {"key": entry.key, "object": entry.obj.name, "wall_angle": entry.wall_angle,
            "object_yaw": entry.object_yaw, "seed": entry.seed, "trials": settings.trials,
            "successes": successes, "grids": [pack_grid(g) for g in grids]}


def _task(args) -> dict:
    return measure_entry(*args)


def collect(settings: CollectSettings, out: str | os.PathLike, workers: int = 1, progress: bool = False,
            backend: str = "process", address: str | None = None) -> int:
    """Measure every entry not yet in ``OUT/entries.jsonl``; returns the number of entries in it.

    Args:
        settings: hand, scoops, objects, scenes per object, trials, augmentation, seed.
        out: the dataset folder (created); ``entries.jsonl`` and ``dataset.json`` go there.
        workers: processes, or the CPUs of a local Ray instance.
        progress: show a progress bar.
        backend: ``"process"`` (a local process pool) or ``"ray"`` (one Ray task per entry,
            retried if its worker dies; the entries are the same).
        address: with ``backend="ray"``, the cluster to join (``"auto"``, ``"ray://host:10001"``);
            None starts a local Ray instance with ``workers`` CPUs.
    """
    settings.check()
    check_backend(backend)
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    scoops = resolve_scoop_list(settings.hand, settings.scoops)
    objects = resolve_objects(settings.objects)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    meta = {**asdict(settings), "scoops": [name for name, _ in scoops],
            "catalog": {name: None if d is None else d.to_dict() for name, d in scoops},
            "objects": [o.name for o in objects], "scoops_arg": settings.scoops,
            "grid": {"size": GRID_SIZE, "extent": GRID_EXTENT}, **result_stamp(settings.engine),
            "seed_scheme": SEED_SCHEME}
    pin_settings(out / SETTINGS_FILE, meta, "a dataset collected",
                 legacy={**LEGACY_STAMP, "seed_scheme": 1, "engine": "pybullet"})
    entries = make_entries(objects, settings.entries_per_object, settings.seed)
    log = out / ENTRIES_FILE
    done = {row["key"] for row in read_entries(log)}
    todo = [e for e in entries if e.key not in done]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(entries), initial=len(entries) - len(todo), desc=f"{settings.hand} collect",
                   unit="scene")
    try:
        with appender(log, after=lambda row: bar.update() if bar else None) as append:
            tasks = [(settings, scoops, e) for e in todo]
            for _, row in run_tasks(_task, tasks, workers, backend, address):
                append(row)
    finally:
        if bar:
            bar.close()
    return len(read_entries(log))
