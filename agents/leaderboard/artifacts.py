"""What the ``select`` track builds before its rows run: the collected dataset and the supervised CNN on it.

The dataset is ``scoop-gym collect``'s (:func:`scoop_gym.agents.selector.collect.collect`, resumable by entry,
settings pinned in its ``dataset.json``) with the manifest's ``dataset`` settings and the hand's catalog; the CNN
is ``scoop-gym train-selector``'s (:func:`scoop_gym.agents.selector.train.train_selector` with the manifest's
``selector`` settings), saved as ``selector.pt`` with its learning curve. Both live in ``OUT/data/<unit>/``.
"""

from __future__ import annotations

import time
from pathlib import Path

DATASET_DIR = "data"
SELECTOR_FILE = "selector.pt"


def folder(out: str | Path, name: str) -> Path:
    """The folder of the artifact unit named ``name``."""
    return Path(out) / DATASET_DIR / name


def build_dataset(spec: dict, where: Path, workers: int = 1, progress: bool = False) -> dict:
    """Collect (or finish collecting) the dataset of ``spec`` into ``where``; the artifact's record fields."""
    from scoop_gym.agents.selector.collect import CollectSettings, collect

    c = spec["collect"]
    settings = CollectSettings(hand=spec["hand"], scoops=c["scoops"], objects=c["objects"],
                               entries_per_object=int(c["entries_per_object"]), trials=int(c["trials"]),
                               augment=int(c["augment"]), seed=int(c["seed"]), engine=spec["engine"])
    start = time.perf_counter()
    n = collect(settings, where, workers=workers, progress=progress)
    return {"scenes": n, "seconds": time.perf_counter() - start}


def build_selector(spec: dict, dataset: Path, where: Path) -> dict:
    """Train the CNN of ``spec`` on ``dataset``; writes ``where/selector.pt`` (and its ``.png`` curve)."""
    from scoop_gym.agents.selector.data import load_dataset
    from scoop_gym.agents.selector.train import learning_curve_png, save_checkpoint, train_selector

    from scoop_gym.atomic import atomic_write_bytes

    t = spec["train"]
    data = load_dataset(dataset)
    start = time.perf_counter()
    result = train_selector(data.X, data.Y, groups=data.groups, seed=int(t["seed"]), epochs=int(t["epochs"]),
                            batch_size=int(t["batch_size"]), lr=float(t["lr"]), val_fraction=float(t["val_fraction"]),
                            patience=t["patience"])
    where.mkdir(parents=True, exist_ok=True)
    meta = result.meta(scoop_names=data.scoops, hand=data.hand, dataset=str(dataset),
                       catalog=data.settings.get("catalog"), scenes=int(data.groups.max()) + 1)
    save_checkpoint(where / SELECTOR_FILE, result.model, meta)
    atomic_write_bytes(where / "selector.png", learning_curve_png(result.history, f"{data.hand} selector"))
    return {"seconds": time.perf_counter() - start}
