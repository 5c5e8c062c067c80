"""The selector's dataset: voxel grids of scenes, labelled with every catalog scoop's measured success rate.

A dataset folder holds:

* ``dataset.json`` — the settings: ``hand``, ``scoops`` (names, in label order), ``catalog`` (each scoop's design
  in SI, null for no scoop), ``objects``, ``entries_per_object``, ``trials``, ``augment``, ``seed``, and
  ``grid`` (``size`` cells per side, ``extent`` m).
* ``entries.jsonl`` — one JSON object per scene, appended as each is measured:
  ``{key, object, wall_angle, object_yaw, seed, trials, successes: [per scoop], grids: [...]}``. ``grids``
  holds the scene's grid first, then its augmented copies; each is ``base64(np.packbits(grid))`` of the
  ``(size, size, size)`` uint8 occupancy in C order (x into the wall, y, z up). The label of scoop ``j`` is
  ``successes[j] / trials``, shared by the scene's grids.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scoop_gym.jsonl import read_jsonl

# The grid codec lives with the grid (scoop_gym reads datasets too: ScoopSelect-v0's dataset mode); re-exported here.
from scoop_gym.perception.voxels import pack_grid as pack_grid
from scoop_gym.perception.voxels import unpack_grid

SETTINGS_FILE = "dataset.json"
ENTRIES_FILE = "entries.jsonl"


def read_entries(path: str | os.PathLike) -> list[dict]:
    """Rows of an ``entries.jsonl`` (a line torn by a kill is skipped); one per key, first wins."""
    return read_jsonl(path, "key")


@dataclass(frozen=True)
class Dataset:
    """A loaded dataset.

    Attributes:
        X: grids, ``(n, 1, size, size, size)`` float32 in {0, 1}.
        Y: labels, ``(n, N)`` float32 success rates, in the order of ``scoops``.
        groups: ``(n,)`` scene index of each grid (augmented copies share their scene's): split by it.
        objects: ``(n,)`` object name of each grid.
        augmented: ``(n,)`` whether a grid is an augmented copy.
        wall_angles: ``(n,)`` γc of each grid's scene, rad.
        object_yaws: ``(n,)`` ψ of each grid's scene, rad.
        scoops: the scoop names.
        hand: the hand.
        settings: ``dataset.json``.
    """

    X: np.ndarray
    Y: np.ndarray
    groups: np.ndarray
    objects: np.ndarray
    augmented: np.ndarray
    wall_angles: np.ndarray
    object_yaws: np.ndarray
    scoops: list[str]
    hand: str
    settings: dict


def load_dataset(folder: str | os.PathLike) -> Dataset:
    """Load a dataset folder written by ``scoop-gym collect``."""
    folder = Path(folder)
    settings_path = folder / SETTINGS_FILE
    if not settings_path.is_file():
        raise FileNotFoundError(f"no {SETTINGS_FILE} in dataset folder {str(folder)!r}")
    settings = json.loads(settings_path.read_text(encoding="utf-8"))
    size = int(settings["grid"]["size"])
    # Sorted by key: the file holds entries in the order the pool finished them, which varies from run to run.
    rows = sorted(read_entries(folder / ENTRIES_FILE), key=lambda row: row["key"])
    if not rows:
        raise ValueError(f"{folder}: no entries yet")
    X, Y, groups, objects, augmented, walls, yaws = [], [], [], [], [], [], []
    for g, row in enumerate(rows):
        label = np.asarray(row["successes"], dtype=np.float32) / float(row["trials"])
        for i, text in enumerate(row["grids"]):
            X.append(unpack_grid(text, size))
            Y.append(label)
            groups.append(g)
            objects.append(row["object"])
            augmented.append(i > 0)
            walls.append(row["wall_angle"])
            yaws.append(row["object_yaw"])
    return Dataset(np.asarray(X, dtype=np.float32)[:, None], np.asarray(Y, dtype=np.float32), np.asarray(groups),
                   np.asarray(objects), np.asarray(augmented), np.asarray(walls), np.asarray(yaws),
                   list(settings["scoops"]), settings["hand"], settings)


LABELS_FILE = "labels.json"
"""What ``scoop-gym collect`` writes beside the entries: :func:`label_summary` of the whole dataset."""


def label_summary(folder: str | os.PathLike) -> dict:
    """How much a dataset's labels tell its scoops apart, per scene (one row of ``entries.jsonl``).

    Returns:
        ``{"hand", "scoops", "scenes", "trials_per_scoop", "mean_success": {scoop: rate over every trial},
        "scenes_all_equal": scenes where every scoop scored the same, "scenes_single_best": scenes where one scoop
        scored strictly best, "single_best": {scoop: such scenes}}``.
    """
    folder = Path(folder)
    settings = json.loads((folder / SETTINGS_FILE).read_text(encoding="utf-8"))
    rows = sorted(read_entries(folder / ENTRIES_FILE), key=lambda row: row["key"])
    if not rows:
        raise ValueError(f"{folder}: no entries yet")
    scoops = list(settings["scoops"])
    successes = np.array([row["successes"] for row in rows], dtype=float)  # (scenes, scoops)
    trials = np.array([row["trials"] for row in rows], dtype=float)
    best = successes.max(axis=1, keepdims=True)
    leaders = successes == best
    single = leaders.sum(axis=1) == 1
    return {"hand": settings["hand"], "scoops": scoops, "scenes": len(rows), "trials_per_scoop": int(trials.max()),
            "mean_success": {s: float(successes[:, j].sum() / trials.sum()) for j, s in enumerate(scoops)},
            "scenes_all_equal": int((successes == successes[:, :1]).all(axis=1).sum()),
            "scenes_single_best": int(single.sum()),
            "single_best": {s: int((single & leaders[:, j]).sum()) for j, s in enumerate(scoops)}}


def label_report(summary: dict) -> str:
    """The summary as a Markdown table, one row per measure."""
    singles = ", ".join(f"{s} {k}" for s, k in sorted(summary["single_best"].items(), key=lambda kv: -kv[1]) if k)
    rows = [("scenes", f"{summary['scenes']} ({summary['trials_per_scoop']} trials per scoop each)"),
            ("mean success per scoop", " / ".join(f"{s} {r:.0%}" for s, r in summary["mean_success"].items())),
            ("scenes where all scoops score the same", f"{summary['scenes_all_equal']} of {summary['scenes']}"),
            ("scenes with a single best scoop",
             f"{summary['scenes_single_best']}" + (f" ({singles})" if singles else ""))]
    return "\n".join([f"| {summary['hand']} | |", "|---|---|", *(f"| {a} | {b} |" for a, b in rows)]) + "\n"
