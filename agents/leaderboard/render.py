"""``leaderboard.md`` from ``results.json`` alone: every number on the page is read from the results.

    text = render(json.loads(Path("OUT/results.json").read_text()))
"""

from __future__ import annotations

TRACK_TITLES = {"control": "Track control (the grasp)", "select": "Track select (the scoop for a scene)",
                "design": "Track design (a scoop per object–wall pair)"}


def _ci(value, ci) -> str:
    if value is None:
        return "–"
    return f"{value:.2f} [{ci[0]:.2f}, {ci[1]:.2f}]"


def _seconds(s: float) -> str:
    if s < 120:
        return f"{s:.1f} s"
    return f"{s / 60:.1f} min" if s < 7200 else f"{s / 3600:.1f} h"


def _paused(cost: dict) -> str:
    paused = cost.get("paused_seconds_left_out", 0.0)
    return f", less {_seconds(paused)} of pauses from outside (`pauses.jsonl`)" if paused else ""


def _header(results: dict, title: bool) -> list[str]:
    p, prov = results["protocol"], results["provenance"]
    engines = results["engines"]
    stamp = results["stamps"][engines[0]]
    lock = "no lock file" if prov["lock"] is None else f"lock {prov['lock']}" + (
        ", the lock's" if prov["locked"] else ", not the lock's")
    mujoco = f", MuJoCo model version {stamp['mujoco_model_version']}" if "mujoco_model_version" in stamp else ""
    transfer = (f"; also evaluated on {', '.join(engines[1:])}: the references and each track's best learned row"
                if engines[1:] else "")
    cost = results["cost"]
    lines = ([f"# Learning benchmark{' (quick run)' if results['quick'] else ''}", ""] if title else []) + [
             f"Physics version {stamp['physics_version']}{mujoco}; dependency set {prov['dependencies']} ({lock}). "
             f"Trained and evaluated on {engines[0]}{transfer}.", "",
             f"Seeds {', '.join(map(str, p['seeds']))} per learned row and per stochastic reference (one for a "
             f"deterministic reference); {p['eval_episodes']} evaluation episodes per seed and split (env seed "
             f"{p['eval_seed']}), the same for every policy of a track. A seed's score is its success rate over "
             f"them (design: the mean dynamic success of its designs over the held-out pairs). IQM, mean and their "
             f"{round(100 * p['confidence'])} % stratified-bootstrap intervals over seeds ({p['bootstrap_reps']} "
             f"resamples); P(> ref): probability of improvement over the track's reference row "
             f"({p['poi_reps']} resamples), after Agarwal et al. 2021 (rliable).", "",
             f"Made from `results.json` ({results['created']}, manifest {results['manifest_sha256']}). "
             f"{'The rows so far' if results.get('partial') else 'The whole run'}: "
             f"{cost['units']} units, {_seconds(cost['worker_seconds'])} of worker time (each unit's own wall "
             f"time, summed{_paused(cost)}), {_seconds(cost['worker_seconds'] / 2)} on 2 workers kept busy.", ""]
    partial = results.get("partial")
    if partial:
        lines[-1:-1] = ["", f"**A partial board**: {partial['units_done']} of the plan's {partial['units_planned']} "
                            "units are done (the transfer engines' units come on top); the rows below are those "
                            "whose every seed is done. The rows still to run are listed at the end; the run "
                            "resumes with the command that started it."]
    return lines


def _headroom(results: dict, track: str, hand: str) -> list[str]:
    entry = next((h for h in results["headroom"] if h["track"] == track and h["hand"] == hand), None)
    if entry is None:
        return []
    ref, best = entry["best_reference"], entry["best_learned"]
    beating = entry["learned_beating_reference"]
    verdict = (f"Learned rows that beat `{entry['reference']}` (P(> ref) interval above 0.5): "
               f"{', '.join(f'`{b}`' for b in beating)}." if beating else
               f"No learned row beats `{entry['reference']}` (none has its P(> ref) interval above 0.5).")
    return [f"**Headroom** ({entry['split']}): the best reference, {ref['label']}, IQM "
            f"{_ci(ref['iqm'], ref['iqm_ci95'])}, against the best learned row, {best['label']}, "
            f"{_ci(best['iqm'], best['iqm_ci95'])}: {entry['gap']:+.2f}. {verdict}", ""]


def _table(results: dict, track: str, hand: str) -> list[str]:
    engines = results["engines"]
    rows = [r for r in results["rows"] if r["track"] == track and r["hand"] == hand]
    main = [r for r in rows if r["engine"] == engines[0]]
    if not main:
        return []
    other = {(r["policy"], r["engine"]): r for r in rows if r["engine"] != engines[0]}
    splits = list(main[0]["splits"])
    ref = main[0]["reference"]
    head = ["policy", "seeds", f"{splits[0]} IQM [CI]", "mean [CI]", f"P(> {ref}) [CI]"]
    head += [f"{s} IQM [CI]" for s in splits[1:]] + [f"{e} IQM [CI]" for e in engines[1:]]
    if track == "design":
        head += ["evaluations / pair", "design trials / pair", "s / pair"]
    head += ["env steps / seed", "wall / seed"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in main:
        best = " **(best learned)**" if r["best_learned"] else ""
        cells = [f"{r['label']}{best}", str(len(r["seeds"])), _ci(r["iqm"], r["iqm_ci95"]),
                 _ci(r["mean"], r["mean_ci95"]), _ci(r["p_improvement"], r["p_improvement_ci95"])]
        cells += [_ci(r["splits"][s]["iqm"], r["splits"][s]["iqm_ci95"]) for s in splits[1:]]
        for e in engines[1:]:
            t = other.get((r["policy"], e))
            cells.append(_ci(t["iqm"], t["iqm_ci95"]) if t else "–")
        if track == "design":
            cells += [f"{r['cost']['evaluations_per_pair']:.0f}", f"{r['cost'].get('trials_per_pair', 0.0):.0f}",
                      f"{r['cost']['seconds_per_pair']:.2f}"]
        cells += [f"{r['env_steps']:,.0f}", _seconds(r["wall_seconds"])]
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _design_verdict(results: dict, hand: str) -> list[str]:
    entry = next((v for v in results.get("design_verdict", []) if v["hand"] == hand), None)
    if entry is None or not entry["candidates"]:
        return []
    ref, limit = entry["reference"], entry["cost_limit"]
    parts = []
    for c in entry["candidates"]:
        training = "" if c["training_seconds"] is None else f", after {_seconds(c['training_seconds'])} of training"
        parts.append(f"{c['label']} {_ci(c['iqm'], c['iqm_ci95'])}, P(> {ref}) "
                     f"{_ci(c['p_improvement'], c['p_improvement_ci95'])} at {c['cost_ratio']:.1f}× its seconds per "
                     f"pair{training}")
    if entry["default"]:
        verdict = (f"`{entry['default']}` beats the GA within {limit:g}× its cost: by issue 24's rule it is "
                   f"`scoop-gym design --hand {hand}`'s default (`--method {entry['default']}`).")
    else:
        verdict = (f"No method of `scoop-gym design` that uses rollouts beats the GA's designs within {limit:g}× its "
                   f"cost per pair: the GA stays its default on this hand.")
    amortized = [c for c in entry["candidates"] if c["qualifies"] and not c.get("design_method", True)]
    if amortized:
        verdict += (" " + ", ".join(f"`{c['policy']}`" for c in amortized) + " qualifies too but is a trained "
                    "designer, not a per-pair method: it cannot be the default.")
    ga = _ci(entry["reference_iqm"], entry["reference_iqm_ci95"])
    return [f"**Design with rollouts** (against `{ref}`, IQM {ga}, {entry['reference_seconds_per_pair']:.2f} s per "
            f"pair): {'; '.join(parts)}. {verdict}", ""]


def render(results: dict, image_prefix: str = "", title: bool = True) -> str:
    """The leaderboard page (Markdown) of ``results`` (the dict in ``results.json``).

    Args:
        results: the results.
        image_prefix: put before each curve's path (relative to ``results.json``'s folder): the path from the page
            to that folder, e.g. ``"leaderboard/"`` for docs/leaderboard.md showing docs/leaderboard/results.json.
        title: begin with the page's title (a page that embeds the board has its own).
    """
    lines = _header(results, title)
    curves = {(c["track"], c["hand"]): c["png"] for c in results["curves"]}
    for track in results["tracks"]:
        rows = [r for r in results["rows"] if r["track"] == track]
        if not rows:
            continue
        what = "held-out object–wall pairs" if track == "design" else "evaluation episodes"
        lines += [f"## {TRACK_TITLES.get(track, track)}: `{rows[0]['env_id']}`", "",
                  f"{rows[0]['episodes_per_seed']} {what} per seed; P(> ref) is over `{rows[0]['reference']}`.", ""]
        for hand in results["hands"]:
            table = _table(results, track, hand)
            if not table:
                continue
            lines += [f"### {hand}", "", *table, "", *_headroom(results, track, hand)]
            if track == "design":
                lines += _design_verdict(results, hand)
            if (track, hand) in curves:
                lines += [f"![{track} {hand}: training success over env steps, IQM and 25–75 % band over seeds]"
                          f"({image_prefix}{curves[(track, hand)]})", ""]
    if results.get("partial"):
        lines += ["## Still to run", "", "| track | policy | hand | engine | units done |", "|---|---|---|---|---|"]
        lines += [f"| {m['track']} | {m['policy']} | {m['hand']} | {m['engine']} | {m['done']} of {m['planned']} |"
                  for m in results["partial"]["still_to_run"]]
        lines.append("")
    if results["skipped"]:
        lines += ["## Not run", ""]
        lines += [f"- {s['track']}, {s['policy']} ({s['hand']}): {s['reason']}" for s in results["skipped"]]
        lines.append("")
    return "\n".join(lines)
