"""Running one unit of the plan (:class:`.manifest.Unit`) into its record for ``runs.jsonl``.

* ``artifact`` — the ``select`` track's dataset or CNN (:mod:`.artifacts`);
* ``reference`` — a reference policy evaluated on the track's fixed episodes (:mod:`.episodes`) or held-out
  pairs (:mod:`.design`);
* ``learned`` — :func:`train_agent` (``scoop_gym.agents.rl.train.train``) into ``OUT/units/<unit>/``, then the
  same evaluation; the record holds the run folder, its env steps and seconds, and its learning curve;
* ``transfer`` — a finished unit's policy (trained model, reference policy, or its designs) on another engine.

A record: the unit's identity and ``spec``, ``splits`` (``{split: {"values": one score per episode or pair, ...}}``),
``wall_seconds`` (the whole unit), ``finished`` (UTC), and the kind's own fields. A learned unit that was killed
left a partial folder: it is removed and the unit trained again from the start.
"""

from __future__ import annotations

import os
import shutil
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import yaml

from . import artifacts, design, episodes
from .curves import seed_curve
from .manifest import Unit, resolve_placeholders

UNITS_DIR = "units"


@dataclass
class Context:
    """What a unit needs beyond its spec: the output folder, the folder names of the plan's units (by key), the
    records of the units it depends on, and how to run (picklable, for a process pool)."""

    out: str
    names: dict[str, str]
    records: dict[str, dict] = field(default_factory=dict)
    protocol: dict = field(default_factory=dict)
    workers: int = 1
    force_dummy: bool = False  # DummyVecEnv for training (units already run in parallel processes)
    progress: bool = False


def train_agent(**kwargs) -> Path:
    """Train one agent (:func:`scoop_gym.agents.rl.train.train`); returns its run folder."""
    from scoop_gym.agents.rl.train import train

    return train(**kwargs)


def unit_folder(out: str | os.PathLike, name: str) -> Path:
    return Path(out) / UNITS_DIR / name


def _paths(spec: dict, ctx: Context) -> dict[str, str]:
    keys = spec.get("artifacts") or {}
    paths = {}
    if "dataset" in keys:
        paths["dataset"] = str(artifacts.folder(ctx.out, ctx.names[keys["dataset"]]))
    if "selector" in keys:
        paths["selector"] = str(artifacts.folder(ctx.out, ctx.names[keys["selector"]]) / artifacts.SELECTOR_FILE)
    return paths


def _artifact(unit: Unit, ctx: Context) -> dict:
    where = artifacts.folder(ctx.out, unit.name)
    if unit.row == "dataset":
        return artifacts.build_dataset(unit.spec, where, ctx.workers, ctx.progress)
    dataset = artifacts.folder(ctx.out, ctx.names[unit.spec["dataset"]])
    return artifacts.build_selector(unit.spec, dataset, where)


def _reference(unit: Unit, ctx: Context) -> dict:
    spec = unit.spec
    if spec["track"] == "design":
        designs, extra = design.reference_designs(spec, ctx.records.get(spec.get("budget_match")))
        return {"splits": design.score(spec, designs, unit.engine), "designs": designs, **extra}
    return {"splits": episodes.evaluate_reference(spec, unit.engine, _paths(spec, ctx))}


def _learned(unit: Unit, ctx: Context) -> dict:
    import json

    spec, row = unit.spec, unit.spec["row"]
    folder = unit_folder(ctx.out, unit.name)
    if folder.exists():
        shutil.rmtree(folder)  # a killed attempt: nothing in it counts
    folder.mkdir(parents=True)
    hp_file = folder / "hyperparams.yml"
    hp_file.write_text(yaml.safe_dump({row["algo"]: row["hyperparams"]}, sort_keys=False), encoding="utf-8")
    env_kwargs = {**resolve_placeholders(spec["train_env_kwargs"], _paths(spec, ctx)), **spec["hand_env_kwargs"],
                  "engine": unit.engine}
    run = train_agent(env_id=spec["env_id"], algo=row["algo"], hand=unit.hand, seed=unit.seed, out=folder,
                      hyperparams=hp_file, overrides={"vec_env": "dummy"} if ctx.force_dummy else None,
                      env_kwargs=env_kwargs, tensorboard=False, command=f"scoop-gym leaderboard ({unit.name})")
    from scoop_gym.agents.rl.config import check_hyperparams
    from scoop_gym.agents.rl.train import MONITOR_DIR, TRAIN_FILE, read_monitor

    info = json.loads((Path(run) / TRAIN_FILE).read_text(encoding="utf-8"))
    success_key = check_hyperparams(dict(row["hyperparams"]), row["algo"])["success_key"]
    curve = seed_curve(read_monitor(Path(run) / MONITOR_DIR), success_key, row["steps"],
                       int(ctx.protocol.get("curve_points", 100)), int(ctx.protocol.get("curve_window", 50)))
    out = {"run": os.path.relpath(run, ctx.out), "train": {"env_steps": info["env_steps"],
           "seconds": info["wall_seconds"], "episodes": info["episodes"], "success_key": success_key},
           "curve": curve}
    if spec["track"] == "design":
        designs = design.model_designs(run, spec)
        return {**out, "splits": design.score(spec, designs, unit.engine), "designs": designs}
    return {**out, "splits": episodes.evaluate_model(run, spec, unit.engine, folder)}


def _transfer(unit: Unit, ctx: Context) -> dict:
    source = ctx.records[unit.spec["source"]]
    spec = source["spec"]
    out = {"source": unit.spec["source"], "trained_on": unit.spec["trained_on"],
           **({"train": source["train"]} if "train" in source else {})}
    if spec["track"] == "design":
        return {**out, "splits": design.score(spec, source["designs"], unit.engine), "designs": source["designs"]}
    if source["kind"] == "learned":
        run = Path(ctx.out) / source["run"]
        return {**out, "splits": episodes.evaluate_model(run, spec, unit.engine, run.parent)}
    return {**out, "splits": episodes.evaluate_reference(spec, unit.engine, _paths(spec, ctx))}


_RUNNERS = {"artifact": _artifact, "reference": _reference, "learned": _learned, "transfer": _transfer}


def run_unit(task: tuple[Unit, Context]) -> dict:
    """Run one unit; its record (a module-level function of one argument, for :func:`scoop_gym.parallel.run_tasks`)."""
    unit, ctx = task
    start = time.perf_counter()
    fields = _RUNNERS[unit.kind](unit, ctx)
    return {"key": unit.key, "kind": unit.kind, "track": unit.track, "row": unit.row, "hand": unit.hand,
            "engine": unit.engine, "seed": unit.seed, "name": unit.name, "spec": unit.spec,
            "wall_seconds": time.perf_counter() - start,
            "finished": datetime.now(timezone.utc).isoformat(timespec="seconds"), **fields}
