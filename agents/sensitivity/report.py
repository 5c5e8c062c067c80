"""The sensitivity study's plots and page, rendered from its results file alone (no figure typed by hand)."""

from __future__ import annotations

import io
from pathlib import Path

from scoop_gym.atomic import atomic_write_bytes

PERCENT = ("softhand_best_minus_none", "ssg_designs_minus_os", "ssg_best_minus_os", "ssg_catalog_minus_os")
COUNTS = ("ssg_k", "softhand_k")
"""Conclusions that are counts: robust when equal at every setting (the others when their sign holds)."""


def _fmt(conclusion: str, value) -> str:
    if value is None:
        return "–"
    if conclusion in PERCENT:
        return f"{100 * value:+.0f} pts"
    if conclusion.endswith("_k"):
        return f"{value:g}"
    return f"{value:+.2f}"


def _interval(conclusion: str, row: dict) -> str:
    low, high = row.get("low"), row.get("high")
    if low is None or high is None:
        return ""
    if conclusion.endswith("_k"):
        return f" ({low:g}–{high:g} over EM seeds)"
    if conclusion in PERCENT:
        return f" [{100 * low:+.0f}, {100 * high:+.0f}]"
    return f" [{low:+.2f}, {high:+.2f}]"


def tornado_plots(result: dict, out: str | Path) -> dict[str, str]:
    """One tornado plot per conclusion beside ``out``: per parameter, the conclusion's range over its settings
    around the default's value (largest swing on top). Returns ``{conclusion: file name}``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    files = {}
    for conclusion, meta in result["conclusions"].items():
        base = result["defaults"].get(conclusion, {}).get("value")
        rows = [r for r in result["rows"] if r["conclusion"] == conclusion and r["estimate"] is not None]
        if base is None or not rows:
            continue
        scale = 100.0 if conclusion in PERCENT else 1.0
        spans = {}
        for r in rows:
            lo, hi = spans.get(r["parameter"], (base, base))
            spans[r["parameter"]] = (min(lo, r["estimate"]), max(hi, r["estimate"]))
        order = sorted(spans, key=lambda p: spans[p][1] - spans[p][0])
        fig, ax = plt.subplots(figsize=(7.0, 0.35 * len(order) + 1.4))
        for i, p in enumerate(order):
            lo, hi = spans[p]
            ax.barh(i, (hi - lo) * scale, left=lo * scale, color="#4c72b0" if hi > lo else "#999999", height=0.6)
        ax.axvline(base * scale, color="black", lw=1)
        if conclusion not in COUNTS:
            ax.axvline(0.0, color="#c44e52", lw=0.8, ls="--")
        ax.set_yticks(range(len(order)), order, fontsize=8)
        unit = " (points)" if conclusion in PERCENT else ""
        ax.set_xlabel(f"{conclusion}{unit}; black: default", fontsize=8)
        ax.set_title(meta["what"], fontsize=9)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=110)
        plt.close(fig)
        name = f"{out.stem}-{conclusion}.png"
        atomic_write_bytes(out.with_name(name), buf.getvalue())
        files[conclusion] = name
    return files


FLAT_DROP = 0.01
"""An objective drop below this (median over the optima, for ±10 % of a parameter's range) makes a direction flat."""
DYNAMIC_CHANGE = 0.15
"""A mean |change| of dynamic success at least this (15 points) means dynamics constrains that direction."""


def findings(result: dict) -> list[str]:
    """What the study says, in sentences computed from the results file: each conclusion's label, the K BIC keeps
    and what changes it, and the objective's flat directions with dynamics' verdict on each."""
    out = []
    labels, defaults = result["labels"], result["defaults"]
    for name, meta in result["conclusions"].items():
        lab = labels.get(name)
        if lab is None:
            continue
        base = defaults[name]
        value = f"{_fmt(name, base.get('value'))}{_interval(name, base)}"
        if lab["label"] == "robust":
            out.append(f"{meta['what']}: {value} at the defaults, and **robust**: it holds at every setting tried.")
        elif lab["label"] == "depends":
            moves = "; ".join(f"`{b['parameter']}` = {b['value']:g} gives {_fmt(name, b['estimate'])}"
                              f"{_interval(name, b)}" for b in lab["breaks"])
            out.append(f"{meta['what']}: {value} at the defaults; it **depends on** "
                       f"{', '.join(f'`{p}`' for p in lab['on'])} ({moves}).")
        else:
            clears = (" It clears zero at: " + ", ".join(f"`{b['parameter']}` = {b['value']:g}" for b in lab["breaks"])
                      + ".") if lab["breaks"] else ""
            out.append(f"{meta['what']}: {value} at the defaults, **inconclusive** (the interval includes "
                       f"zero).{clears}")
    for hand, flat in result.get("flat_directions", {}).items():
        rows = flat["parameters"]
        flat_dirs = [p for p, v in rows.items() if v["objective_drop_median"] is not None
                     and v["objective_drop_median"] < FLAT_DROP]
        if not flat_dirs:
            out.append(f"{hand}: no design parameter is flat for the objective around the GA's optima "
                       f"(each ±10 % move drops it by {FLAT_DROP:g} or more, median).")
            continue
        blind = [p for p in flat_dirs if (rows[p].get("success_change_mean_abs") or 0.0) >= DYNAMIC_CHANGE]
        truth = [p for p in flat_dirs if p not in blind]
        sentence = (f"{hand}: the objective is flat (median drop under {FLAT_DROP:g} for a ±10 % move) along "
                    f"{', '.join(flat_dirs)} around the GA's optima ({flat['pairs']} pairs).")
        if blind:
            sentence += (f" Dynamics does constrain {', '.join(blind)} there (mean |change| of success "
                         f"{DYNAMIC_CHANGE:.0%} or more): a blind spot of the objective.")
        if truth:
            sentence += (f" Along {', '.join(truth)} dynamics does not move either (under {DYNAMIC_CHANGE:.0%}): "
                         "the hand's truth, not the objective's blind spot.")
        out.append(sentence)
    return out


def render(result: dict, command: str | None = None, images: str = "") -> str:
    """The Markdown page of a results file: protocol, each conclusion's label, value and settings, the tornado
    plots (under ``images``), the flat directions."""
    b = result["budget"]
    cmd = command or ("scoop-gym validate --what sensitivity" + (" --quick" if result["quick"] else "")
                      + f" --engine {result['engine']} --out OUT.json")
    lines = [
        f"Physics version {result['physics_version']}, engine {result['engine']}, "
        f"dependency set `{result['stamp'].get('dependencies')}`"
        + (", **quick budgets**" if result["quick"] else "") + f"; regenerate with `{cmd}`.",
        "",
        "Protocol: each stated parameter at each of its settings, the others at their defaults. Table I "
        f"comparisons on `{b['table_objects']}` × {b['angles']} wall angles × {b['seeds']} randomized seeds per scoop; "
        f"GA designs of `{b['design_objects']}` × {b['orientations']} wall angles (population {b['population']}, "
        f"stall {b['stall_generations']}), {b['pairs']} of those pairs tried dynamically with {b['pair_seeds']} seeds "
        f"and {b['random_designs']} random designs each; the catalog on `{b['catalog_objects']}`; BIC over EM seeds "
        f"{', '.join(map(str, b['em_seeds']))} (K ≤ {b['kmax']}). Intervals: 95 % percentile bootstraps "
        f"({b['bootstrap']} resamples) over scenes (differences, paired) or pairs (ρ). "
        "**robust**: the same sign, interval clear of zero, at every setting (a count: the same count); "
        "**depends on**: the parameters at whose settings that fails; **inconclusive**: the default's own interval "
        "includes zero.",
        "",
        "| conclusion | at the defaults | label |",
        "|---|---|---|",
    ]
    for name, meta in result["conclusions"].items():
        lab = result["labels"].get(name)
        if lab is None:
            continue
        base = result["defaults"][name]
        word = {"robust": "**robust**", "depends": "**depends on** " + ", ".join(f"`{p}`" for p in lab["on"]),
                "inconclusive": "**inconclusive**" + (" (clears at: " + ", ".join(f"`{p}`" for p in lab["on"]) + ")"
                                                      if lab["on"] else "")}[lab["label"]]
        lines.append(f"| {meta['what']} | {_fmt(name, base.get('value'))}{_interval(name, base)} | {word} |")
    lines += ["", "## Findings", ""] + [f"- {f}" for f in findings(result)]
    lines += ["", "## Each conclusion over the settings", ""]
    for name, meta in result["conclusions"].items():
        rows = [r for r in result["rows"] if r["conclusion"] == name]
        if not rows:
            continue
        lines += [f"### `{name}`: {meta['what']}", ""]
        if name in result.get("plots", {}):
            lines += [f"![{name}]({images}{result['plots'][name]})", ""]
        lines += ["| parameter | setting | value |", "|---|---|---|"]
        for r in rows:
            setting = f"{r['value']:g} {r['unit']}".strip() + (" (default)" if r["default"] else "")
            lines.append(f"| `{r['parameter']}` | {setting} | {_fmt(name, r['estimate'])}{_interval(name, r)} |")
        lines.append("")
    lines += ["## Flat directions of the objective", "",
              "Around the GA's optima on the study's feasible pairs, each design parameter moved by ±"
              f"{100 * next(iter(result['flat_directions'].values()))['step']:.0f} % of its range: how much the "
              "quasi-static objective drops (median, max), and the dynamic success at the optima and at the moved "
              "designs on the same scenes (mean |change| per pair and side).", ""]
    for hand, flat in result["flat_directions"].items():
        lines += [f"**{hand}** ({flat['pairs']} pairs)", "",
                  "| parameter | objective drop, median | max | success at optima | moved | mean abs change |",
                  "|---|---|---|---|---|---|"]
        for p, v in flat["parameters"].items():
            def f(x, pct=False):
                return "–" if x is None else (f"{100 * x:.0f} %" if pct else f"{x:.3f}")
            lines.append(f"| {p} | {f(v['objective_drop_median'])} | {f(v['objective_drop_max'])} | "
                         f"{f(v.get('success_optimum'), True)} | {f(v.get('success_moved'), True)} | "
                         f"{f(v.get('success_change_mean_abs'), True)} |")
        lines.append("")
    lines += ["## Parameters and their ranges", "",
              "| parameter | hands | unit | default | settings | why this range |", "|---|---|---|---|---|---|"]
    for p in result["parameters"]:
        lines.append(f"| `{p['name']}` | {', '.join(p['hands'])} | {p['unit']} | {p['default']:g} | "
                     f"{', '.join(f'{v:g}' for v in p['values'])} | {p['reason']} |")
    return "\n".join(lines) + "\n"


def page(result: dict, agreement: dict | None = None, command: str | None = None, images: str = "") -> str:
    """The whole page (docs/sensitivity.md): what the study is, the engine it ran on with the engines' agreement
    (``agreement``: the results of ``validate --what engines``, or None), then :func:`render`."""
    engine = result["engine"]
    why = ""
    if agreement is not None:
        why = (f" The engines agree within {100 * agreement['tolerance']:.0f} points on "
               f"{100 * agreement['agreement']:.1f} % of the (object, scoop) cells and end "
               f"{100 * agreement['trial_agreement']:.1f} % of the trials alike at physics version "
               f"{agreement.get('physics_version', result['physics_version'])} (docs/engines.md), so the study runs "
               f"on MuJoCo, the faster engine (docs/engines.md, Throughput); `--engine pybullet` runs it on PyBullet.")
    head = [
        "# Sensitivity of the conclusions to the stated parameters",
        "",
        "No source gives some of the model's parameters (docs/modelling.md, \"Stated values and their plausible "
        "ranges\"): the SSG's finger geometry, open posture, closed angles and tendon, the SoftHand's {H} and drive "
        "torque, both hands' closure and damping times, pad friction and contact radius, the scoop hinge, and the "
        "scene's randomization. This study varies each, one at a time, over its plausible range and re-measures the "
        f"project's headline conclusions at every setting, on {engine}.{why}",
        "",
    ]
    return "\n".join(head) + render(result, command, images)
