"""The VoxNet selector (SPEC §2): shapes, learning a grid-dependent best scoop, determinism, early stopping,
masked labels, checkpoints that load with ``weights_only=True``, and inference helpers.

The data are synthetic: a wall slab plus one ball at a random place; scoop 0 works on big balls, scoop 1 on
small ones, scoop 2 is a coin toss everywhere. Labels are measured rates (successes out of 10 trials).
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from scoop_gym.agents.selector.model import VoxNet  # noqa: E402
from scoop_gym.agents.selector.predict import as_grids, predict, select  # noqa: E402
from scoop_gym.agents.selector.train import (  # noqa: E402
    fit_report,
    load_checkpoint,
    random_shift,
    save_checkpoint,
    train_selector,
)

G = 32
NAMES = ["1A", "1B", "OS"]
RATES_BIG = (0.9, 0.1, 0.5)  # true success rates of the three scoops on a big ball
RATES_SMALL = (0.1, 0.9, 0.5)


@pytest.fixture(scope="module", autouse=True)
def _two_threads():
    """Few threads: fast on a shared 2-core machine, and the determinism claims hold per thread count."""
    before = torch.get_num_threads()
    torch.set_num_threads(2)
    yield
    torch.set_num_threads(before)


def ball_scenes(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` grids (wall slab at x = 28..29, a ball of radius 5–7 or 2–3.5 cells at a random place resting at
    any height), their measured rates ``(n, 3)`` (k/10) and the index of the truly best scoop."""
    rng = np.random.default_rng(seed)
    i, j, k = np.meshgrid(np.arange(G), np.arange(G), np.arange(G), indexing="ij")
    big = rng.random(n) < 0.5
    X = np.zeros((n, 1, G, G, G), dtype=np.float32)
    for s in range(n):
        r = rng.uniform(5.0, 7.0) if big[s] else rng.uniform(2.0, 3.5)
        c = rng.uniform([8.0, 8.0, r], [22.0, 24.0, 20.0])
        X[s, 0] = (i - c[0]) ** 2 + (j - c[1]) ** 2 + (k - c[2]) ** 2 <= r * r
        X[s, 0, 28:30] = 1.0
    p = np.where(big[:, None], RATES_BIG, RATES_SMALL)
    Y = (rng.binomial(10, p) / 10).astype(np.float32)
    return X, Y, np.where(big, 0, 1)


def bce(p: np.ndarray, y: np.ndarray) -> float:
    p = np.clip(p, 1e-7, 1 - 1e-7)
    return float(np.mean(-(y * np.log(p) + (1 - y) * np.log(1 - p))))


@pytest.fixture(scope="module")
def trained():
    X, Y, _ = ball_scenes(200, seed=0)
    result = train_selector(X, Y, seed=0, epochs=5, batch_size=16, patience=None)
    return X, Y, result


def _weights(model):
    return {k: v.clone() for k, v in model.state_dict().items()}


def _same_weights(a, b) -> bool:
    return a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)


# ------------------------------------------------------------------------------------------------------- model

@pytest.mark.parametrize("n_scoops", [1, 4])
def test_shapes_follow_voxnet(n_scoops):
    model = VoxNet(n_scoops).eval()
    x = torch.from_numpy(ball_scenes(3, seed=1)[0])
    assert model.n_features == 32 * 6**3 == 6912
    conv1 = model.features[:3](x)
    assert conv1.shape == (3, 32, 14, 14, 14)
    assert model.features[3:5](conv1).shape == (3, 32, 12, 12, 12)
    logits = model(x)
    assert logits.shape == (3, n_scoops)
    proba = model.predict_proba(x)
    assert torch.allclose(proba, torch.sigmoid(logits))
    assert ((proba > 0) & (proba < 1)).all()
    with pytest.raises(ValueError, match="shape"):
        model(x[:, :, :16])
    with pytest.raises(ValueError):
        VoxNet(0)


def test_shift_augmentation_moves_along_y_and_z_and_never_wraps():
    x = torch.zeros(200, 1, G, G, G)
    x[:, 0, 10, 16, 16] = 1.0  # one voxel in the middle
    x[:, 0, 5, 0, 31] = 1.0  # one at the y = 0, z = 31 corner
    out = random_shift(x, np.random.default_rng(0), max_shift=2)
    offsets = set()
    for grid in out[:, 0]:
        cells = torch.nonzero(grid).tolist()
        assert 1 <= len(cells) <= 2  # the middle voxel stays, the corner one may fall off
        middle = [c for c in cells if c[0] == 10]
        assert len(middle) == 1
        offsets.add((middle[0][1] - 16, middle[0][2] - 16))
        for cx, cy, cz in cells:
            if cx == 5:  # the corner voxel, if kept, moved inward: never wrapped to the far side
                assert cy <= 2 and cz >= 29
    assert offsets == {(dy, dz) for dy in range(-2, 3) for dz in range(-2, 3)}
    assert x.sum() == 400  # the input is left alone


# ---------------------------------------------------------------------------------------------------- training

def test_learns_which_scoop_fits_the_object(trained):
    X, Y, result = trained
    constant = Y[result.train_indices].mean(axis=0)  # the best grid-blind predictor
    constant_bce = bce(np.broadcast_to(constant, Y[result.val_indices].shape), Y[result.val_indices])
    assert result.val_loss < constant_bce - 0.12, (result.val_loss, constant_bce)

    X_test, _, best = ball_scenes(100, seed=99)
    rates = predict(result.model, X_test)
    assert rates.shape == (100, 3) and rates.dtype == np.float32
    assert np.mean(rates.argmax(axis=1) == best) >= 0.9
    assert np.all(np.abs(rates[:, 2] - 0.5) < 0.25)  # the coin-toss scoop stays near 0.5

    assert result.epochs_run == 5 and not result.stopped_early
    assert len(result.history["train_loss"]) == len(result.history["val_loss"]) == 5
    assert result.val_loss == min(result.history["val_loss"])
    assert result.val_loss == result.history["val_loss"][result.best_epoch - 1]
    assert result.settings["n_train"] == 160 and result.settings["n_val"] == 40
    assert not set(result.train_indices) & set(result.val_indices)
    report = fit_report(result)
    assert "best epoch" in report and "val BCE" in report and "5/5 epochs" in report


def test_same_seed_same_weights_and_history():
    X, Y, _ = ball_scenes(24, seed=2)
    kwargs = dict(epochs=2, batch_size=8, augment=True)
    torch.manual_seed(123)
    rng_before = torch.get_rng_state()
    a = train_selector(X, Y, seed=7, **kwargs)
    assert torch.equal(torch.get_rng_state(), rng_before)  # the caller's torch RNG is left alone
    torch.manual_seed(456)  # ... and does not matter
    b = train_selector(X, Y, seed=7, **kwargs)
    c = train_selector(X, Y, seed=8, **kwargs)
    assert _same_weights(_weights(a.model), _weights(b.model))
    assert a.history["train_loss"] == b.history["train_loss"]
    assert a.history["val_loss"] == b.history["val_loss"]
    assert np.array_equal(a.val_indices, b.val_indices)
    assert not _same_weights(_weights(a.model), _weights(c.model))
    assert a.settings["augment"] == {"shift_yz": 2}


def test_early_stopping_keeps_the_best_epoch():
    X, _, _ = ball_scenes(24, seed=3)
    Y = np.random.default_rng(3).random((24, 2)).astype(np.float32)  # unrelated to the grids: nothing to learn
    result = train_selector(X, Y, seed=0, epochs=60, batch_size=8, lr=3e-3, patience=3, val_fraction=0.25)
    assert result.stopped_early
    assert result.epochs_run < 60
    assert result.epochs_run == result.best_epoch + 3
    assert all(v >= result.val_loss for v in result.history["val_loss"][result.best_epoch:])
    # the returned weights are the best epoch's, not the last one's
    val = result.val_indices
    assert bce(predict(result.model, X[val]), Y[val]) == pytest.approx(result.val_loss, abs=1e-5)
    assert result.history["val_loss"][-1] > result.val_loss


def test_unmeasured_labels_do_not_change_training():
    X, Y, _ = ball_scenes(24, seed=4)
    mask = np.random.default_rng(4).random(Y.shape) < 0.7
    mask[:, 0] = True
    changed = Y.copy()
    changed[~mask] = 1.0 - changed[~mask]
    with_nan = Y.copy()
    with_nan[~mask] = np.nan
    kwargs = dict(epochs=2, batch_size=8)
    a = train_selector(X, Y, mask=mask, seed=0, **kwargs)
    b = train_selector(X, changed, mask=mask, seed=0, **kwargs)
    c = train_selector(X, with_nan, mask=mask, seed=0, **kwargs)
    for other in (b, c):
        assert _same_weights(_weights(a.model), _weights(other.model))
        assert a.history["val_loss"] == other.history["val_loss"]
    # and the mask matters: counting the (changed) unmeasured labels trains a different network
    d = train_selector(X, changed, seed=0, **kwargs)
    assert not _same_weights(_weights(a.model), _weights(d.model))
    assert a.settings["n_labels"] == int(mask.sum())
    # a scoop never measured gets no gradient: its output row keeps its initial weights, epoch after epoch
    mask[:, 2] = False
    one = train_selector(X, changed, mask=mask, seed=0, epochs=1, batch_size=8).model.head[3]
    three = train_selector(X, changed, mask=mask, seed=0, epochs=3, batch_size=8).model.head[3]
    assert torch.equal(one.weight[2], three.weight[2]) and torch.equal(one.bias[2], three.bias[2])
    assert not torch.equal(one.weight[1], three.weight[1])
    with pytest.raises(ValueError, match="mask"):
        train_selector(X, with_nan, seed=0, **kwargs)  # NaN counted as measured


def test_validation_holds_out_whole_scenes():
    X, Y, _ = ball_scenes(24, seed=6)
    groups = np.arange(24) // 4  # six scenes, each with three augmented copies sharing its label
    result = train_selector(X, Y, groups=groups, seed=1, epochs=1, batch_size=8, val_fraction=0.34)
    val_groups = set(groups[result.val_indices])
    assert len(val_groups) == 2 and len(result.val_indices) == 8
    assert not val_groups & set(groups[result.train_indices])
    assert result.settings["n_groups"] == 6 and result.settings["n_val_groups"] == 2


def test_bad_training_input_is_refused():
    X, Y, _ = ball_scenes(4, seed=5)
    with pytest.raises(ValueError):
        train_selector(X, Y[:3])
    with pytest.raises(ValueError):
        train_selector(X, Y * 2.0)
    with pytest.raises(ValueError):
        train_selector(X[:, :, :, :, :16], Y)


# ------------------------------------------------------------------------------------------------- checkpoints

def test_checkpoint_round_trip(trained, tmp_path):
    X, _, result = trained
    path = tmp_path / "runs" / "ssg_selector.pt"
    save_checkpoint(path, result.model, result.meta(scoop_names=NAMES, hand="ssg"))
    assert [p.name for p in path.parent.iterdir()] == [path.name]  # no temporary file left behind

    raw = torch.load(path, weights_only=True)  # nothing but tensors and plain data inside
    assert raw["meta"]["scoop_names"] == NAMES and raw["meta"]["hand"] == "ssg"

    model, meta = load_checkpoint(path)
    assert meta["n_scoops"] == 3 and meta["grid_size"] == G and meta["best_epoch"] == result.best_epoch
    assert meta["history"]["val_loss"] == result.history["val_loss"]
    assert meta["settings"]["lr"] == 1e-3
    assert not model.training
    assert np.array_equal(predict(model, X[:20]), predict(result.model, X[:20]))


def test_checkpoint_meta_must_be_plain_and_consistent(tmp_path):
    model = VoxNet(3)
    with pytest.raises(ValueError, match="JSON"):
        save_checkpoint(tmp_path / "a.pt", model, {"rates": np.zeros(3)})
    with pytest.raises(ValueError, match="scoop_names"):
        save_checkpoint(tmp_path / "b.pt", model, {"scoop_names": ["1A", "1B"]})
    assert not list(tmp_path.iterdir())


def _corrupt_files(tmp_path):
    good = tmp_path / "good.pt"
    save_checkpoint(good, VoxNet(3), {"scoop_names": NAMES})
    data = good.read_bytes()
    files = {}
    files["text"] = tmp_path / "notes.pt"
    files["text"].write_text("not a checkpoint\n")
    files["truncated"] = tmp_path / "truncated.pt"
    files["truncated"].write_bytes(data[: len(data) // 2])
    files["pickle"] = tmp_path / "pickle.pt"
    files["pickle"].write_bytes(pickle.dumps({"format": "scoop_gym.selector.voxnet"}, protocol=2))
    files["foreign"] = tmp_path / "foreign.pt"
    torch.save({"weight": torch.zeros(3)}, files["foreign"])
    files["whole_module"] = tmp_path / "module.pt"  # torch.save(model): needs unpickling code, refused
    torch.save(VoxNet(3), files["whole_module"])
    payload = torch.load(good, weights_only=True)
    payload["state_dict"]["head.3.weight"] = torch.zeros(4, 128)
    payload["state_dict"]["head.3.bias"] = torch.zeros(4)
    files["wrong_shape"] = tmp_path / "wrong_shape.pt"
    torch.save(payload, files["wrong_shape"])
    return files


CORRUPT = ["text", "truncated", "pickle", "foreign", "whole_module", "wrong_shape"]


@pytest.mark.parametrize("kind", CORRUPT)
def test_a_file_that_is_not_a_checkpoint_raises_value_error(tmp_path, kind):
    path = _corrupt_files(tmp_path)[kind]
    with pytest.raises(ValueError, match=path.name):
        load_checkpoint(path)


def test_missing_checkpoint_raises_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_checkpoint(tmp_path / "nothing.pt")


# --------------------------------------------------------------------------------------------------- inference

def test_predict_and_select_accept_the_grids_perception_returns(trained):
    X, _, result = trained
    model = result.model
    uint8 = X[:5, 0].astype(np.uint8)  # (n, G, G, G) uint8, as ScoopSelect-v0 observes
    rates = predict(model, X[:5])
    model.train()  # predict must switch dropout off, and give the mode back
    try:
        assert np.array_equal(predict(model, X[:5]), rates)
        assert model.training
    finally:
        model.eval()
    assert np.array_equal(predict(model, uint8), rates)
    # another batch size may pick another oneDNN kernel: equal up to float rounding
    np.testing.assert_allclose(predict(model, uint8[0])[0], rates[0], atol=1e-6)
    np.testing.assert_allclose(predict(model, X[:5], batch_size=2), rates, atol=1e-6)
    picks = select(model, uint8, NAMES)
    assert len(picks) == 5
    for (best, by_name), row in zip(picks, rates, strict=True):
        assert list(by_name) == NAMES
        assert best == NAMES[int(np.argmax(row))]
        assert math.isclose(by_name[best], float(row.max()))
    with pytest.raises(ValueError):
        select(model, uint8, NAMES[:2])
    with pytest.raises(ValueError):
        as_grids(np.zeros((2, 2, G, G, G)), G)
