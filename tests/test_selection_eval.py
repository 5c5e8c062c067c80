"""Selection metrics against hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest
from scoop_gym.agents.selector import evaluate as ev
from scoop_gym.agents.selector.data import Dataset


def _data(objects, Y, augmented=None):
    n = len(objects)
    aug = np.zeros(n, bool) if augmented is None else np.asarray(augmented)
    return Dataset(X=np.zeros((n, 1, 32, 32, 32), np.float32), Y=np.asarray(Y, np.float32),
                   groups=np.arange(n), objects=np.asarray(objects), augmented=aug, wall_angles=np.zeros(n),
                   object_yaws=np.zeros(n), scoops=["A", "B"], hand="ssg", settings={})


def test_metrics_of_every_method(monkeypatch):
    # Training: the small can prefers A, the big box B; B is better on average.
    train = _data(["drink_can", "large_box", "large_box"], [[1.0, 0.0], [0.0, 1.0], [0.2, 0.8]])
    # Test: a can-like scene (A best) and a box-like one (B best); the augmented row is ignored.
    test = _data(["pringles_standing", "tea_box", "tea_box"], [[0.8, 0.2], [0.4, 0.6], [0.0, 0.0]],
                 augmented=[False, False, True])
    monkeypatch.setattr("scoop_gym.agents.selector.predict.predict",
                        lambda model, X: np.array([[0.9, 0.1], [0.9, 0.1]]))  # a "selector" that always says A
    r = ev.evaluate_selection(None, train, test)
    m = r["methods"]
    assert r["test_scenes"] == 2 and r["train_scenes"] == 3
    assert m["oracle"] == {"agreement": 1.0, "regret": 0.0, "success": pytest.approx(0.7), "picks": {"A": 1, "B": 1}}
    assert m["selector (CNN)"]["agreement"] == 0.5 and m["selector (CNN)"]["regret"] == pytest.approx(0.1)
    assert m["best on average"]["picks"] == {"A": 0, "B": 2}  # B: mean 0.6 against 0.4
    assert m["best on average"]["regret"] == pytest.approx(0.3)  # 0.8 - 0.2 on the can scene
    # Nearest neighbour: the tall chips can is nearest the can (A), the tea box nearest the large box (B).
    assert m["nearest neighbour"]["picks"] == {"A": 1, "B": 1} and m["nearest neighbour"]["regret"] == 0.0
    assert m["random"]["success"] == pytest.approx(0.5) and m["random"]["regret"] == pytest.approx(0.2)
    assert "| oracle | 100% |" in ev.report(r)
    assert "| best on average (always B) |" in ev.report(r)  # what the constant choice picks
    assert "| pringles_standing |" in ev.report(r) and "| pringles_standing |" not in ev.report(r, per_object=False)
    can, box = r["per_object"]["pringles_standing"], r["per_object"]["tea_box"]
    assert can["predicted"] == pytest.approx({"A": 0.9, "B": 0.1})
    assert can["top_pick_succeeds_most"] and not box["top_pick_succeeds_most"]  # A is best on the can only
    assert ev.plot_png(r)[:4] == b"\x89PNG"
    test.settings["trials"] = 5
    vs = ev.evaluate_selection(None, train, test, reference="B")["versus_reference"]
    assert vs["trials"] == 10  # 2 scenes x 5 trials
    assert vs["selected"]["success"] == pytest.approx(0.6) and vs["reference_scoop"]["success"] == pytest.approx(0.4)
    lo, hi = vs["selected"]["ci95"]
    assert (lo, hi) == pytest.approx((0.3127, 0.8318), abs=1e-4)  # Wilson 95 % of 6/10
    with pytest.raises(ValueError, match="reference"):
        ev.evaluate_selection(None, train, test, reference="OS")


def test_mismatched_datasets_are_refused():
    a = _data(["drink_can"], [[1.0, 0.0]])
    b = Dataset(**{**a.__dict__, "scoops": ["A", "C"]})
    with pytest.raises(ValueError, match="differ"):
        ev.evaluate_selection(None, a, b)


def test_versus_reference_counts_whole_trials_from_float32_rates(monkeypatch):
    # Stored rates are float32: 1/3 and 2/3 over 3 trials sum to 97.99999 over 49 scenes, not 98.
    rates = [[2 / 3, 1 / 3]] * 49
    train = _data(["drink_can"] * 2, [[1.0, 0.0], [0.0, 1.0]])
    test = _data(["tea_box"] * 49, rates)
    test.settings["trials"] = 3
    monkeypatch.setattr("scoop_gym.agents.selector.predict.predict", lambda model, X: np.tile([0.9, 0.1], (49, 1)))
    vs = ev.evaluate_selection(None, train, test, reference="B")["versus_reference"]
    assert vs["trials"] == 147
    assert vs["selected"]["success"] == 98 / 147 and vs["reference_scoop"]["success"] == 49 / 147
