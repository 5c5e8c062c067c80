"""How well does a selector pick scoops on scenes it never saw? Against random, best-on-average, nearest
neighbour on object dimensions, and the oracle.

Both datasets come from ``scoop-gym collect`` with the same hand and scoops: ``train`` is what the selector
learned from, ``test`` holds the new scenes (e.g. the ``novel`` objects), each labelled with every scoop's
measured success rate. On each test scene (its un-augmented grid):

* the **oracle** picks a scoop with the best measured rate;
* the **selector** picks the scoop the CNN rates highest;
* **best on average** always picks the scoop with the best mean rate over the training scenes;
* **nearest neighbour** picks the best scoop of the training scene whose object is closest in
  (height, depth toward the wall, breadth along it), each standardized over the training scenes (ties broken
  toward the scoop that is better on average);
* **random** picks uniformly (its expected value is reported).

Per method: top-1 agreement with the oracle (a pick that ties the best counts), mean regret (best rate minus the
picked scoop's rate) and mean success (the picked scoop's rate).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from scoop_gym.objects import ObjectSpec, get_object
from scoop_gym.stats import wilson_interval

from .data import Dataset


def scene_features(obj: ObjectSpec, wall_angle: float, object_yaw: float) -> np.ndarray:
    """(height, depth toward the wall, breadth along it) of an object in a scene, m."""
    c, s = math.cos(object_yaw), math.sin(object_yaw)
    hull = obj.hull_points()
    xy = hull[:, :2] @ np.array([[c, s], [-s, c]])
    u = np.array([math.cos(wall_angle), math.sin(wall_angle)])
    v = np.array([-u[1], u[0]])
    return np.array([obj.height, np.ptp(xy @ u), np.ptp(xy @ v)])


def _scenes(data: Dataset, objects: dict[str, ObjectSpec] | None):
    """Un-augmented rows: labels (m, N), features (m, 3), grids (m, 1, G, G, G), object names."""
    keep = ~data.augmented
    names = data.objects[keep]
    lookup = objects or {}
    specs = [lookup[n] if n in lookup else get_object(n) for n in names]
    feats = np.array([scene_features(o, w, y) for o, w, y in
                      zip(specs, data.wall_angles[keep], data.object_yaws[keep], strict=True)])
    return data.Y[keep], feats, data.X[keep], names


def evaluate_selection(model, train: Dataset, test: Dataset, objects: dict[str, ObjectSpec] | None = None,
                       reference: str | None = None,
                       pickers: Mapping[str, Callable[[np.ndarray], np.ndarray]] | None = None) -> dict:
    """Agreement, regret and success of the selector and the baselines on the test scenes (see module doc).

    ``pickers``: more selectors scored the same way, by name: each maps the test grids ``(m, 1, G, G, G)``
    (float32) to one scoop index per scene (e.g. an RL policy's choice).

    ``reference``: a scoop of the catalog (the original scoop ``OS``, or ``none``) that the selected scoop is
    compared with, per object and overall, with 95 % Wilson intervals over the test trials.
    """
    from .predict import predict

    if train.scoops != test.scoops or train.hand != test.hand:
        raise ValueError(f"train and test datasets differ: {train.hand} {train.scoops} vs {test.hand} "
                         f"{test.scoops}")
    Y_train, F_train, _, _ = _scenes(train, objects)
    Y, F, X, names = _scenes(test, objects)
    best = Y.max(axis=1)
    scale = F_train.std(axis=0)
    scale[scale == 0] = 1.0
    nearest = np.argmin((((F[:, None, :] - F_train[None]) / scale) ** 2).sum(-1), axis=1)
    predicted = predict(model, X)
    picks = {
        "selector (CNN)": predicted.argmax(axis=1),
        "best on average": np.full(len(Y), int(Y_train.mean(axis=0).argmax())),
        # Ties (common: every scoop succeeds) break toward the scoop that is better on average.
        "nearest neighbour": (Y_train[nearest] + 1e-6 * Y_train.mean(axis=0)).argmax(axis=1),
    }
    for name, picker in (pickers or {}).items():
        pick = np.asarray(picker(X)).astype(int).reshape(-1)
        if pick.shape != (len(Y),) or pick.min(initial=0) < 0 or pick.max(initial=0) >= len(test.scoops):
            raise ValueError(f"picker {name!r} must give one scoop index in [0, {len(test.scoops) - 1}] per scene")
        picks[name] = pick
    picks["oracle"] = Y.argmax(axis=1)
    rows = {}
    for method, pick in picks.items():
        rate = Y[np.arange(len(Y)), pick]
        rows[method] = {"agreement": float(np.mean(rate >= best - 1e-9)), "regret": float(np.mean(best - rate)),
                        "success": float(np.mean(rate)), "picks": {s: int((pick == j).sum())
                                                                    for j, s in enumerate(test.scoops)}}
    ties = Y >= best[:, None] - 1e-9
    rows["random"] = {"agreement": float(ties.mean(axis=1).mean()), "regret": float((best - Y.mean(axis=1)).mean()),
                      "success": float(Y.mean()), "picks": None}
    per_object = {}
    for name in dict.fromkeys(names):
        m = names == name
        per_object[str(name)] = {"scenes": int(m.sum()), "oracle": float(best[m].mean()),
                                 "selector": float(Y[m, picks["selector (CNN)"][m]].mean()),
                                 "rates": {s: float(Y[m, j].mean()) for j, s in enumerate(test.scoops)},
                                 "predicted": {s: float(predicted[m, j].mean()) for j, s in enumerate(test.scoops)},
                                 "top_pick_succeeds_most": bool(Y[m, int(predicted[m].mean(axis=0).argmax())].mean()
                                                                >= Y[m].mean(axis=0).max() - 1e-9)}
    result = {"hand": test.hand, "scoops": test.scoops, "test_scenes": int(len(Y)),
              "train_scenes": int(len(Y_train)), "scenes_where_scoops_differ": int((~ties).any(axis=1).sum()),
              "methods": rows, "per_object": per_object}
    if reference is not None:
        if reference not in test.scoops:
            raise ValueError(f"reference scoop {reference!r} is not among the test scoops {test.scoops}")
        trials = int(test.settings.get("trials", 1))
        j = test.scoops.index(reference)
        selected = Y[np.arange(len(Y)), picks["selector (CNN)"]]
        n = len(Y) * trials
        # Successes per scene are whole trials; the stored rates are float32 (3 * 0.6666667 != 2 exactly).
        k_sel = int(np.rint(selected.astype(np.float64) * trials).sum())
        k_ref = int(np.rint(Y[:, j].astype(np.float64) * trials).sum())
        result["versus_reference"] = {
            "reference": reference, "trials": n,
            "selected": {"success": k_sel / n, "ci95": wilson_interval(k_sel, n)},
            "reference_scoop": {"success": k_ref / n, "ci95": wilson_interval(k_ref, n)},
        }
    return result


def plot_png(result: dict) -> bytes:
    """Measured against predicted success per scoop, one panel per test object (the source's Exp 1 view)."""
    import io

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    objects = list(result["per_object"])
    scoops = result["scoops"]
    cols = min(5, len(objects))
    rows = math.ceil(len(objects) / cols)
    fig = Figure(figsize=(2.6 * cols, 2.3 * rows))
    FigureCanvasAgg(fig)
    x = np.arange(len(scoops))
    for i, name in enumerate(objects):
        r = result["per_object"][name]
        ax = fig.add_subplot(rows, cols, i + 1)
        ax.bar(x - 0.2, [r["rates"][s] for s in scoops], 0.4, label="measured")
        ax.bar(x + 0.2, [r["predicted"][s] for s in scoops], 0.4, label="CNN")
        ax.set_xticks(x, scoops, fontsize=7)
        ax.set_ylim(0, 1.05)
        ax.set_title(name, fontsize=8)
        ax.tick_params(labelsize=7)
        if i == 0:
            ax.legend(fontsize=6)
    fig.suptitle(f"{result['hand']}: measured vs predicted success per scoop", fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    return buf.getvalue()


def _method_label(method: str, r: dict) -> str:
    """The method's name, with what the CNN and the constant choice picked (the others' picks say little)."""
    picks = {s: k for s, k in sorted((r.get("picks") or {}).items(), key=lambda kv: -kv[1]) if k}
    if not picks or method not in ("selector (CNN)", "best on average"):
        return method
    if len(picks) == 1:
        return f"{method} (always {next(iter(picks))})"
    return f"{method} (picks {', '.join(f'{s} {k}' for s, k in picks.items())})"


def report(result: dict, per_object: bool = True) -> str:
    """The result as Markdown; ``per_object=False`` leaves out the per-object table (Exp 1's view, shown apart)."""
    lines = [f"# Scoop selection on new scenes — {result['hand']}", "",
             f"{result['test_scenes']} test scenes ({result['scenes_where_scoops_differ']} where the scoops' "
             f"measured rates differ), selector trained on {result['train_scenes']} scenes; scoops "
             f"{', '.join(result['scoops'])}.", "",
             "| method | top-1 agreement with the oracle | mean regret | mean success |", "|---|---|---|---|"]
    for method, r in result["methods"].items():
        lines.append(f"| {_method_label(method, r)} | {r['agreement']:.0%} | {r['regret']:.3f} | {r['success']:.0%} |")
    if per_object:
        lines += ["", "Per object: measured success per scoop, with the CNN's prediction in brackets; does the CNN's "
                      "top pick succeed most?", "",
                  "| object | scenes | oracle | selector | " + " | ".join(result["scoops"]) + " | top pick best |",
                  "|---|---|---|---|" + "---|" * len(result["scoops"]) + "---|"]
        for name, r in result["per_object"].items():
            lines.append(f"| {name} | {r['scenes']} | {r['oracle']:.0%} | {r['selector']:.0%} | "
                         + " | ".join(f"{r['rates'][s]:.0%} ({r['predicted'][s]:.0%})" for s in result["scoops"])
                         + f" | {'yes' if r['top_pick_succeeds_most'] else 'no'} |")
    vs = result.get("versus_reference")
    if vs:
        sel, ref = vs["selected"], vs["reference_scoop"]
        lines += ["", f"Selected scoop against {vs['reference']} over all {vs['trials']} test trials: "
                      f"{sel['success']:.0%} [{sel['ci95'][0]:.0%}, {sel['ci95'][1]:.0%}] against "
                      f"{ref['success']:.0%} [{ref['ci95'][0]:.0%}, {ref['ci95'][1]:.0%}] (95 % Wilson intervals)."]
    return "\n".join(lines) + "\n"
