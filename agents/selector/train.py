"""Training the VoxNet selector on measured success rates, and its checkpoints (SPEC §2).

``train_selector(X, Y)`` fits one network per hand: ``X`` holds ``n`` occupancy grids, ``Y`` the measured grasp
success rate of each of the hand's ``N`` scoops on each grid's scene (soft labels in [0, 1]; a ``mask`` says
which were measured). The loss is binary cross-entropy with logits over the measured labels, minimized with
Adam on mini-batches; a seeded validation split drives early stopping, and the weights of the best validation
epoch are returned.

Everything random is seeded: a NumPy ``Generator(seed)`` draws the split, the epoch shuffles and the
augmentation shifts; ``torch.manual_seed(seed)`` (inside ``torch.random.fork_rng``, so the caller's global torch
RNG is left as it was) draws the initial weights and the dropout masks, and deterministic algorithms are on
while training. Same seed, same data and same ``torch.get_num_threads()`` → identical weights and history.

Checkpoints (:func:`save_checkpoint` / :func:`load_checkpoint`) hold only tensors and JSON-able metadata, so
they load with ``torch.load(path, weights_only=True)``: nothing in them is executed on load.
"""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import os
import time
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from scoop_gym.atomic import atomic_write_bytes

from .model import VOXNET_DROPOUT, VoxNet

Augment = Callable[[torch.Tensor, np.random.Generator], torch.Tensor]
"""An augmentation hook: a training batch ``(B, 1, G, G, G)`` and the training Generator → a batch of that shape."""

MAX_SHIFT = 2
"""Largest voxel shift (cells, 1 cm each in the 32³ scene grid) of ``augment=True``."""

CHECKPOINT_FORMAT = "scoop_gym.selector.voxnet"
CHECKPOINT_VERSION = 1

_EVAL_BATCH = 256
"""Grids per forward pass when computing the validation loss (memory, not results: the loss is a sum)."""


# --------------------------------------------------------------------------------------------------- augmentation

def random_shift(x: torch.Tensor, rng: np.random.Generator, max_shift: int = MAX_SHIFT,
                 dims: tuple[int, ...] = (-2, -1)) -> torch.Tensor:
    """Shift every grid of the batch by its own random whole number of cells along ``dims`` (default y and z).

    Each shift is drawn uniformly from ``-max_shift .. max_shift``. Cells shifted out of the grid are dropped
    and the cells uncovered on the other side are empty (pad + crop): nothing wraps around, unlike ``np.roll``.

    Args:
        x: ``(B, 1, G, G, G)`` grids.
        rng: the Generator the shifts are drawn from.
        max_shift: largest shift, cells (≥ 0; 0 returns ``x``).
        dims: the shifted dimensions of ``x``; the default ``(-2, -1)`` is the scene grid's y (along the wall)
            and z (up).

    Returns:
        A new ``(B, 1, G, G, G)`` tensor.
    """
    if max_shift < 0:
        raise ValueError(f"max_shift must be ≥ 0, got {max_shift}")
    if max_shift == 0:
        return x
    shifts = rng.integers(-max_shift, max_shift + 1, size=(x.shape[0], len(dims)))
    out = torch.zeros_like(x)
    for i, sample_shifts in enumerate(shifts):
        src: list[slice | int] = [i] + [slice(None)] * (x.ndim - 1)
        dst = list(src)
        for dim, s in zip(dims, sample_shifts, strict=True):
            size = x.shape[dim]
            s = int(s)
            src[dim] = slice(0, size - s) if s >= 0 else slice(-s, size)
            dst[dim] = slice(s, size) if s >= 0 else slice(0, size + s)
        out[tuple(dst)] = x[tuple(src)]
    return out


def _resolve_augment(augment: bool | int | Augment | None) -> tuple[Augment | None, Any]:
    """The augmentation function and how ``settings`` records it."""
    if augment is None or augment is False:
        return None, None
    if augment is True:
        augment = MAX_SHIFT
    if isinstance(augment, int):
        if augment < 0:
            raise ValueError(f"augment as a shift must be ≥ 0 cells, got {augment}")
        if augment == 0:
            return None, None
        return (lambda x, rng: random_shift(x, rng, augment)), {"shift_yz": augment}
    if callable(augment):
        return augment, getattr(augment, "__qualname__", repr(augment))
    raise ValueError(f"augment must be None, a bool, a max shift in cells or a callable, got {augment!r}")


# ------------------------------------------------------------------------------------------------------ training

@dataclass
class TrainResult:
    """What :func:`train_selector` returns.

    Attributes:
        model: the network with the weights of the best validation epoch (of the last epoch without a validation
            split), in ``eval()`` mode.
        history: per-epoch lists ``train_loss`` (mean BCE over the measured training labels, with dropout and
            augmentation on, as seen during the epoch), ``val_loss`` (mean BCE over the measured validation
            labels, eval mode; NaN without a validation split) and ``seconds`` (wall time of the epoch).
        best_epoch: the epoch (1-based) whose weights ``model`` holds.
        val_loss: validation BCE of ``model`` (NaN without a validation split).
        epochs_run: epochs trained (< ``settings["epochs"]`` when early stopping stopped the run).
        stopped_early: whether early stopping ended the run.
        seconds: wall time of the whole call.
        settings: the hyperparameters and data sizes, JSON-able.
        train_indices, val_indices: rows of ``X`` in each split, sorted.
    """

    model: VoxNet
    history: dict[str, list[float]]
    best_epoch: int
    val_loss: float
    epochs_run: int
    stopped_early: bool
    seconds: float
    settings: dict[str, Any]
    train_indices: np.ndarray = field(repr=False)
    val_indices: np.ndarray = field(repr=False)

    def meta(self, *, scoop_names: list[str] | None = None, hand: str | None = None,
             **extra: Any) -> dict[str, Any]:
        """Checkpoint metadata for this run: sizes, settings, history, best epoch and validation loss.

        ``scoop_names`` (the outputs' catalog names, in order) and ``hand`` are added when given, then
        ``extra`` (JSON-able values).
        """
        meta: dict[str, Any] = {
            "n_scoops": self.model.n_scoops,
            "grid_size": self.model.grid_size,
            "best_epoch": self.best_epoch,
            "val_loss": None if math.isnan(self.val_loss) else self.val_loss,
            "epochs_run": self.epochs_run,
            "seconds": self.seconds,
            "settings": self.settings,
            "history": {k: [None if math.isnan(v) else v for v in vals] for k, vals in self.history.items()},
        }
        if scoop_names is not None:
            meta["scoop_names"] = list(scoop_names)
        if hand is not None:
            meta["hand"] = hand
        meta.update(extra)
        return meta


def train_selector(
    X: np.ndarray,
    Y: np.ndarray,
    *,
    mask: np.ndarray | None = None,
    groups: np.ndarray | None = None,
    seed: int = 0,
    epochs: int = 200,
    batch_size: int = 32,
    lr: float = 1e-3,
    val_fraction: float = 0.2,
    patience: int | None = 15,
    weight_decay: float = 0.0,
    augment: bool | int | Augment | None = None,
    dropout: float | tuple[float, float, float] = VOXNET_DROPOUT,
    progress: bool = False,
) -> TrainResult:
    """Fit a :class:`VoxNet` to measured success rates.

    Args:
        X: ``(n, 1, G, G, G)`` occupancy grids (0/1; any numeric dtype, used as float32). ``(n, G, G, G)`` is
            taken as one channel.
        Y: ``(n, N)`` success rate of each of the ``N`` scoops on each grid's scene, in [0, 1] (soft labels:
            successes / trials). Entries where ``mask`` is False are ignored and may be NaN.
        mask: ``(n, N)`` bool, True where the label was measured; default all. The loss averages only over
            measured labels, so an unmeasured label has no effect on training.
        groups: ``(n,)`` group of each grid (``Dataset.groups``: a scene and its augmented copies); the
            validation split holds out whole groups, so no copy of a validation scene is trained on. Default:
            every grid its own group.
        seed: seeds the split, the shuffles, the augmentation, the initial weights and the dropout.
        epochs: most epochs to train (each one pass over the training split).
        batch_size: grids per Adam step (32: SPEC §6 times it at ~0.1 s on CPU).
        lr: Adam's learning rate (1e-3, Adam's default, stable for this net at batch 32).
        val_fraction: share of the groups (grids) held out for validation, in [0, 1); 0 trains on all of them,
            without early stopping, and keeps the last epoch's weights.
        patience: stop after this many epochs without a new best validation loss; None never stops early.
        weight_decay: Adam's L2 penalty (0: the dropout layers regularize).
        augment: None/False for none; True or an int ``m`` for random shifts of ``-m .. m`` cells along y and z
            (:func:`random_shift`, ``True`` = ``MAX_SHIFT`` = 2); or a callable ``(batch, rng) -> batch``
            applied to every training batch. Validation grids are never augmented.
        dropout: the network's dropout rates (:class:`VoxNet`).
        progress: show a tqdm bar over the epochs.

    Returns:
        A :class:`TrainResult`.

    Raises:
        ValueError: on inconsistent shapes, labels outside [0, 1] or non-finite where measured, a split with
            no training grid or no measured label, or a bad hyperparameter.
    """
    t_start = time.perf_counter()
    x = _check_grids(X)
    y, m = _check_labels(Y, mask, len(x))
    n, n_scoops = y.shape
    for name, value in (("epochs", epochs), ("batch_size", batch_size)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be a positive int, got {value!r}")
    if patience is not None and (isinstance(patience, bool) or not isinstance(patience, int) or patience < 1):
        raise ValueError(f"patience must be a positive int or None, got {patience!r}")
    if not 0.0 <= val_fraction < 1.0:
        raise ValueError(f"val_fraction must be in [0, 1), got {val_fraction}")
    if not lr > 0.0 or not weight_decay >= 0.0:
        raise ValueError(f"lr must be > 0 and weight_decay ≥ 0, got lr={lr}, weight_decay={weight_decay}")
    augment_fn, augment_setting = _resolve_augment(augment)

    group_ids = _check_groups(groups, n)
    unique = np.unique(group_ids)
    n_val_groups = 0 if val_fraction == 0.0 else max(1, round(val_fraction * len(unique)))
    if len(unique) - n_val_groups < 1:
        raise ValueError(f"{len(unique)} groups of grids leave none to train on after holding out "
                         f"{n_val_groups} for validation")
    rng = np.random.default_rng(seed)
    is_val = np.isin(group_ids, rng.permutation(unique)[:n_val_groups])
    val_idx, train_idx = np.flatnonzero(is_val), np.flatnonzero(~is_val)
    n_val = len(val_idx)
    if not m[train_idx].any():
        raise ValueError("the training split has no measured label")
    if n_val and not m[val_idx].any():
        raise ValueError("the validation split has no measured label: raise val_fraction or measure more labels")

    x_t, y_t, m_t = torch.from_numpy(x), torch.from_numpy(y), torch.from_numpy(m)
    settings: dict[str, Any] = {
        "seed": seed, "epochs": epochs, "batch_size": batch_size, "lr": lr, "val_fraction": val_fraction,
        "patience": patience, "weight_decay": weight_decay, "augment": augment_setting,
        "n_grids": n, "n_groups": int(len(unique)), "n_val_groups": int(n_val_groups),
        "n_train": int(len(train_idx)), "n_val": int(n_val), "n_scoops": n_scoops,
        "n_labels": int(m.sum()), "grid_size": int(x.shape[-1]), "torch_threads": torch.get_num_threads(),
        "torch_version": torch.__version__,
    }

    history: dict[str, list[float]] = {"train_loss": [], "val_loss": [], "seconds": []}
    with torch.random.fork_rng(devices=[]), _deterministic():
        torch.manual_seed(seed)
        model = VoxNet(n_scoops, grid_size=int(x.shape[-1]), dropout=dropout)
        settings["dropout"] = list(model.dropout)
        optimizer = torch.optim.Adam(model.parameters(), lr=lr, weight_decay=weight_decay)
        best_val, best_epoch, best_state, since_best = math.inf, 0, None, 0
        stopped_early = False
        bar = _progress_bar(epochs, progress)
        try:
            for epoch in range(1, epochs + 1):
                t_epoch = time.perf_counter()
                model.train()
                loss_sum, count = 0.0, 0
                order = rng.permutation(train_idx)
                for start in range(0, len(order), batch_size):
                    idx = torch.from_numpy(order[start:start + batch_size])
                    xb, yb, mb = x_t[idx], y_t[idx], m_t[idx]
                    batch_count = int(mb.sum())
                    if batch_count == 0:  # nothing measured here: no gradient, and Adam's momentum must not move
                        continue
                    if augment_fn is not None:
                        xb = augment_fn(xb, rng)
                    loss_total = _bce_sum(model(xb), yb, mb)
                    optimizer.zero_grad(set_to_none=True)
                    (loss_total / batch_count).backward()
                    optimizer.step()
                    loss_sum += float(loss_total.detach())
                    count += batch_count
                history["train_loss"].append(loss_sum / count)
                val = _dataset_bce(model, x_t[val_idx], y_t[val_idx], m_t[val_idx]) if n_val else math.nan
                history["val_loss"].append(val)
                history["seconds"].append(time.perf_counter() - t_epoch)
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(train=f"{history['train_loss'][-1]:.4f}", val=f"{val:.4f}")
                if not n_val:
                    continue
                if val < best_val:
                    best_val, best_epoch, since_best = val, epoch, 0
                    best_state = copy.deepcopy(model.state_dict())
                else:
                    since_best += 1
                    if patience is not None and since_best >= patience:
                        stopped_early = True
                        break
        finally:
            if bar is not None:
                bar.close()
        if best_state is not None:
            model.load_state_dict(best_state)
        else:  # no validation split: the last epoch's weights
            best_epoch = len(history["train_loss"])
            best_val = math.nan
    model.eval()
    return TrainResult(
        model=model, history=history, best_epoch=best_epoch, val_loss=float(best_val),
        epochs_run=len(history["train_loss"]), stopped_early=stopped_early,
        seconds=time.perf_counter() - t_start, settings=settings, train_indices=train_idx, val_indices=val_idx,
    )


def fit_report(result: TrainResult) -> str:
    """One line on a training run: epochs, best epoch, validation BCE, split sizes, wall time."""
    s = result.settings
    stop = f"early stop after {result.epochs_run}" if result.stopped_early else f"{result.epochs_run}"
    train_at_best = result.history["train_loss"][result.best_epoch - 1] if result.best_epoch else math.nan
    return (f"selector: {stop}/{s['epochs']} epochs, best epoch {result.best_epoch}, "
            f"val BCE {result.val_loss:.4f} (train {train_at_best:.4f}), "
            f"{s['n_train']} train / {s['n_val']} val grids × {s['n_scoops']} scoops, {result.seconds:.1f} s")


def _bce_sum(logits: torch.Tensor, targets: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """Sum of the BCE-with-logits terms over the measured labels (unmeasured targets may be NaN)."""
    targets = torch.where(mask, targets, torch.zeros_like(targets))  # NaN · 0 would still be NaN
    terms = torch.nn.functional.binary_cross_entropy_with_logits(logits, targets, reduction="none")
    return torch.where(mask, terms, torch.zeros_like(terms)).sum()


def _dataset_bce(model: VoxNet, x: torch.Tensor, y: torch.Tensor, m: torch.Tensor) -> float:
    """Mean BCE over the measured labels, eval mode, no gradient."""
    was_training = model.training
    model.eval()
    total = 0.0
    with torch.inference_mode():
        for start in range(0, len(x), _EVAL_BATCH):
            sl = slice(start, start + _EVAL_BATCH)
            total += float(_bce_sum(model(x[sl]), y[sl], m[sl]))
    model.train(was_training)
    return total / int(m.sum())


@contextlib.contextmanager
def _deterministic() -> Iterator[None]:
    """Deterministic torch algorithms for the duration (warn-only: an op without a deterministic CPU kernel
    warns rather than fails), then the caller's setting back."""
    enabled = torch.are_deterministic_algorithms_enabled()
    warn_only = torch.is_deterministic_algorithms_warn_only_enabled()
    torch.use_deterministic_algorithms(True, warn_only=True)
    try:
        yield
    finally:
        torch.use_deterministic_algorithms(enabled, warn_only=warn_only)


def _progress_bar(total: int, enabled: bool) -> Any:
    if not enabled:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc="train selector", unit="epoch")


def _check_grids(X: Any) -> np.ndarray:
    x = X.detach().cpu().numpy() if isinstance(X, torch.Tensor) else np.asarray(X)
    if x.ndim == 4:
        x = x[:, None]
    if x.ndim != 5 or x.shape[1] != 1 or not x.shape[2] == x.shape[3] == x.shape[4] or len(x) == 0:
        raise ValueError(f"X must be (n, 1, G, G, G) grids with n ≥ 1, got shape {x.shape}")
    x = np.ascontiguousarray(x, dtype=np.float32)
    if not np.isfinite(x).all():
        raise ValueError("X holds non-finite values")
    return x


def _check_groups(groups: Any, n: int) -> np.ndarray:
    if groups is None:
        return np.arange(n)
    g = np.asarray(groups)
    if g.shape != (n,):
        raise ValueError(f"groups must be one label per grid, shape ({n},), got {g.shape}")
    return g


def _check_labels(Y: Any, mask: Any, n: int) -> tuple[np.ndarray, np.ndarray]:
    y = np.array(Y, dtype=np.float32)
    if y.ndim != 2 or y.shape[0] != n or y.shape[1] < 1:
        raise ValueError(f"Y must be (n={n}, N ≥ 1) success rates, got shape {y.shape}")
    m = np.ones(y.shape, dtype=bool) if mask is None else np.asarray(mask)
    if m.shape != y.shape or m.dtype != bool:
        raise ValueError(f"mask must be a bool array of Y's shape {y.shape}, got {m.dtype} {m.shape}")
    measured = y[m]
    if not (np.isfinite(measured).all() and (measured >= 0).all() and (measured <= 1).all()):
        raise ValueError("measured labels must be success rates in [0, 1] (mark unmeasured ones in mask)")
    y[~m] = 0.0
    return y, np.ascontiguousarray(m)


# --------------------------------------------------------------------------------------------------- checkpoints

def save_checkpoint(path: str | os.PathLike[str], model: VoxNet, meta: Mapping[str, Any] | None = None) -> Path:
    """Write ``model`` and ``meta`` to ``path`` (atomically: a temporary file in the same folder, then
    ``os.replace``; parent folders are created).

    The file is a ``torch.save`` of a dict holding only the format tag, the network's constructor arguments,
    its ``state_dict`` (tensors) and ``meta``, so :func:`load_checkpoint` can use ``weights_only=True``.

    Args:
        path: the file to write (``.pt`` by convention).
        model: the network.
        meta: JSON-able metadata (str keys; str, int, float, bool, None, lists and dicts of them), e.g.
            :meth:`TrainResult.meta`: ``n_scoops``, ``scoop_names``, ``hand``, ``grid_size``, ``history``,
            ``settings``. ``n_scoops`` and ``grid_size`` are filled in from the model when missing.

    Returns:
        The path written.

    Raises:
        ValueError: if ``meta`` is not JSON-able or disagrees with the model (``n_scoops``, ``grid_size``,
            number of ``scoop_names``).
    """
    if not isinstance(model, VoxNet):
        raise ValueError(f"model must be a VoxNet, got {type(model).__name__}")
    try:
        plain = json.loads(json.dumps(dict(meta or {}), allow_nan=False))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"checkpoint meta must be plain JSON-able data (no NaN, arrays or objects): {exc}") from exc
    plain.setdefault("n_scoops", model.n_scoops)
    plain.setdefault("grid_size", model.grid_size)
    _check_meta(plain, model.n_scoops, model.grid_size)
    payload = {
        "format": CHECKPOINT_FORMAT,
        "version": CHECKPOINT_VERSION,
        "config": model.config,
        "state_dict": {k: v.detach().cpu().clone() for k, v in model.state_dict().items()},
        "meta": plain,
    }
    buffer = io.BytesIO()
    torch.save(payload, buffer)
    return atomic_write_bytes(path, buffer.getvalue())


def load_checkpoint(path: str | os.PathLike[str]) -> tuple[VoxNet, dict[str, Any]]:
    """Read a checkpoint written by :func:`save_checkpoint` with ``torch.load(weights_only=True)``.

    Returns:
        ``(model, meta)``: the rebuilt network in ``eval()`` mode, and the metadata dict.

    Raises:
        FileNotFoundError: if ``path`` is not a file.
        ValueError: if the file is not a selector checkpoint (unreadable, foreign, another format or version)
            or its weights do not fit the network it describes.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"no selector checkpoint at {p}")
    try:
        payload = torch.load(p, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch.load raises many types (UnpicklingError, RuntimeError, EOFError, ...)
        raise ValueError(f"{p} is not a selector checkpoint: torch.load(weights_only=True) failed: {exc}") from exc
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        raise ValueError(f"{p} is not a selector checkpoint (no format tag {CHECKPOINT_FORMAT!r})")
    if payload.get("version") != CHECKPOINT_VERSION:
        raise ValueError(f"{p}: checkpoint version {payload.get('version')!r}, this code reads {CHECKPOINT_VERSION}")
    config, state, meta = payload.get("config"), payload.get("state_dict"), payload.get("meta")
    if not isinstance(config, dict) or not isinstance(state, dict) or not isinstance(meta, dict):
        raise ValueError(f"{p}: checkpoint lacks its config, state_dict or meta")
    try:
        model = VoxNet(**config)
        model.load_state_dict(state)
        _check_meta(meta, model.n_scoops, model.grid_size)
    except (TypeError, ValueError, RuntimeError) as exc:  # RuntimeError: load_state_dict's size/key mismatch
        raise ValueError(f"{p}: checkpoint does not describe a valid selector: {exc}") from exc
    model.eval()
    return model, meta


def _check_meta(meta: Mapping[str, Any], n_scoops: int, grid_size: int) -> None:
    if meta.get("n_scoops") != n_scoops:
        raise ValueError(f"meta n_scoops={meta.get('n_scoops')!r} but the network has {n_scoops} outputs")
    if meta.get("grid_size") != grid_size:
        raise ValueError(f"meta grid_size={meta.get('grid_size')!r} but the network takes {grid_size}³ grids")
    names = meta.get("scoop_names")
    if names is not None and (not isinstance(names, list) or len(names) != n_scoops
                              or not all(isinstance(s, str) for s in names)):
        raise ValueError(f"meta scoop_names must be {n_scoops} strings, got {names!r}")


def learning_curve_png(history: dict, title: str) -> bytes:
    """Train and validation BCE per epoch, as PNG bytes."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(5, 3.2))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    epochs = range(1, len(history["train_loss"]) + 1)
    ax.plot(epochs, history["train_loss"], label="train")
    ax.plot(epochs, history["val_loss"], label="validation")
    ax.set_xlabel("epoch")
    ax.set_ylabel("binary cross-entropy")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()
