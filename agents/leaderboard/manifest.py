"""The benchmark's manifest (``manifest.yml``, shipped beside this module) and its plan: the runs it asks for.

:func:`load_manifest` reads and checks the file; :func:`make_plan` resolves it for ``quick`` or the full
protocol, keeps the tracks, hands and engines asked for, and expands every row into :class:`Unit` s, one per
(row, hand, engine, seed), plus the artifacts some rows need (the ``select`` track's dataset and CNN). A unit's
``spec`` holds everything its result depends on, the provenance stamp of its engine included; its ``key`` is a
hash of the spec, so a finished unit is found again in ``runs.jsonl`` exactly when nothing it depends on changed.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
from dataclasses import dataclass, field
from importlib.resources import files
from pathlib import Path
from typing import Any

import yaml

from scoop_gym.provenance import result_stamp
from scoop_gym.sim import ENGINES

UNIT_VERSION = 1
"""Version of the unit spec and record format; a change re-runs every unit."""

TRACKS = ("control", "select", "design")
REFERENCE_POLICIES = {
    "control": ("random", "scripted"),
    "select": ("random", "best-constant", "nearest-grid", "cnn", "oracle"),
    "design": ("original", "best-catalog", "ga", "cmaes", "random", "rollout-search", "ga-rerank"),
}
"""The reference policies each track's runner knows (:mod:`.episodes`, :mod:`.design`)."""

ROW_KEYS = {"id", "kind", "policy", "algo", "label", "stochastic", "hyperparams", "steps", "settings",
            "budget_match", "quick"}


def manifest_path() -> Path:
    """The shipped manifest."""
    return Path(str(files("scoop_gym.agents.leaderboard") / "manifest.yml"))


def _hyperparams_file(name: str) -> Path:
    """A hyperparameter YAML named by a row: beside the manifest first, else the RL baselines' shipped one."""
    own = Path(str(files("scoop_gym.agents.leaderboard") / name))
    return own if own.is_file() else Path(str(files("scoop_gym.agents.rl") / "hyperparams" / name))


def load_manifest(path: str | os.PathLike | None = None) -> dict:
    """The checked manifest (the shipped one unless ``path``).

    Raises:
        ValueError: a missing section, an unknown track, row key, kind or reference policy, a duplicate row id, a
            reference or design method_baseline that is not a row.
        OSError: the file cannot be read.
    """
    path = Path(path) if path is not None else manifest_path()
    try:
        m = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ValueError(f"{path}: not valid YAML ({' '.join(str(exc).split())})") from None
    if not isinstance(m, dict) or not {"protocol", "hands", "tracks"} <= set(m):
        raise ValueError(f"{path}: a manifest maps protocol, hands and tracks")
    for name, track in m["tracks"].items():
        if name not in TRACKS:
            raise ValueError(f"{path}: unknown track {name!r}; valid: {', '.join(TRACKS)}")
        ids = [row.get("id") for row in track.get("rows", [])]
        if len(set(ids)) != len(ids) or None in ids:
            raise ValueError(f"{path}: track {name}: every row needs a unique id, got {ids}")
        for row in track["rows"]:
            where = f"{path}: track {name}, row {row['id']}"
            unknown = set(row) - ROW_KEYS
            if unknown:
                raise ValueError(f"{where}: unknown key(s) {', '.join(sorted(unknown))}")
            if row.get("kind") not in ("reference", "learned"):
                raise ValueError(f"{where}: kind must be reference or learned, got {row.get('kind')!r}")
            if row["kind"] == "reference" and row.get("policy") not in REFERENCE_POLICIES[name]:
                raise ValueError(f"{where}: unknown reference policy {row.get('policy')!r}; valid: "
                                 f"{', '.join(REFERENCE_POLICIES[name])}")
            if row["kind"] == "learned" and not ({"algo", "hyperparams", "steps"} <= set(row)):
                raise ValueError(f"{where}: a learned row needs algo, hyperparams and steps")
        if track.get("reference") not in ids:
            raise ValueError(f"{path}: track {name}: reference {track.get('reference')!r} is not one of its rows")
        if name == "design" and track.get("method_baseline") not in ids:
            raise ValueError(f"{path}: track design: method_baseline {track.get('method_baseline')!r} is not one "
                             f"of its rows")
    m["path"] = str(path)
    return m


@dataclass(frozen=True)
class Unit:
    """One run of the plan: a row on one hand, engine and seed (or an artifact: ``kind == "artifact"``)."""

    key: str
    kind: str  # "artifact", "reference", "learned" or "transfer"
    track: str
    row: str
    hand: str
    engine: str
    seed: int | None
    spec: dict = field(compare=False)
    deps: tuple[str, ...] = ()

    @property
    def name(self) -> str:
        """A readable folder name: what the unit is, then its key."""
        seed = "" if self.seed is None else f"-s{self.seed}"
        return f"{self.track}-{self.row}-{self.hand}-{self.engine}{seed}-{self.key}"


@dataclass
class Plan:
    """What a leaderboard run does: its protocol, units in run order, and the rows it cannot run (why)."""

    manifest: dict
    quick: bool
    protocol: dict
    engines: list[str]  # the primary engine first, then the transfer engines
    tracks: list[str]
    hands: list[str]
    units: list[Unit]
    skipped: list[dict]

    @property
    def engine(self) -> str:
        return self.engines[0]


def spec_key(spec: dict) -> str:
    """16 hex digits of the spec's canonical JSON."""
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]


def _merge(base: dict, extra: dict | None) -> dict:
    out = copy.deepcopy(base)
    for k, v in (extra or {}).items():
        if v is None:
            out.pop(k, None)
        else:
            out[k] = copy.deepcopy(v)
    return out


def _quick(block: dict, quick: bool) -> dict:
    """``block`` without its ``quick`` key, with that key's values on top in quick mode (None values kept)."""
    out = {k: copy.deepcopy(v) for k, v in block.items() if k != "quick"}
    if quick:
        for k, v in (block.get("quick") or {}).items():
            out[k] = _merge(out.get(k) or {}, v) if isinstance(v, dict) and isinstance(out.get(k), dict) \
                else copy.deepcopy(v)
    return out


def parse_names(text: str | list[str] | None, valid, what: str) -> list[str] | None:
    """``"a,b"`` -> ``["a", "b"]``, each checked against ``valid`` (None: all)."""
    if text is None:
        return None
    names = [t.strip().lower() for t in (text.split(",") if isinstance(text, str) else text) if t.strip()]
    bad = [n for n in names if n not in valid]
    if bad or not names:
        raise ValueError(f"unknown {what} {', '.join(map(repr, bad)) or repr(text)}; valid: {', '.join(valid)}")
    return list(dict.fromkeys(names))


def _section(row: dict, protocol: dict, quick: bool, track: str) -> tuple[dict | None, str | None]:
    """The resolved hyperparameter section of a learned row, or None and why it cannot run."""
    from scoop_gym.agents.rl.config import ALGOS, check_hyperparams

    hp = row["hyperparams"]
    if "inline" in hp:
        section = copy.deepcopy(hp["inline"])
    else:
        path = _hyperparams_file(hp["file"])
        content = yaml.safe_load(path.read_text(encoding="utf-8"))
        if hp["section"] not in content:
            raise ValueError(f"{path} has no section {hp['section']!r} (track {track}, row {row['id']})")
        section = copy.deepcopy(content[hp["section"]])
    section = _merge(section, hp.get("overrides"))
    if quick:
        section = _merge(section, (protocol.get("overrides") or {}).get(row["algo"]))
        section = _merge(section, (row.get("quick") or {}).get("overrides"))
    section["n_timesteps"] = int(_quick(row, quick)["steps"])
    if row["algo"] not in ALGOS:
        return section, (f"algorithm {row['algo']!r} is not in scoop_gym.agents.rl.config.ALGOS "
                         f"({', '.join(ALGOS)}): agents/rl needs it in ALGOS and algo_class")
    check_hyperparams(section, row["algo"], where=f"manifest track {track}, row {row['id']}")
    return section, None


def _resolved_row(row: dict, protocol: dict, quick: bool, track: str) -> tuple[dict, str | None]:
    out = {k: v for k, v in _quick(row, quick).items() if k not in ("hyperparams", "overrides")}
    out["label"] = row.get("label") or row.get("policy") or row["id"]
    why = None
    if row["kind"] == "learned":
        out["hyperparams"], why = _section(row, protocol, quick, track)
        out["steps"] = int(out["steps"])
    return out, why


def _eval_spec(track: dict, protocol: dict, quick: bool) -> dict:
    if "pairs" in track:
        return {"seed": protocol["eval_seed"], "pairs": _quick(track["pairs"], quick),
                "catalog_pairs": _quick(track.get("catalog_pairs") or {}, quick)}
    return {"seed": protocol["eval_seed"], "episodes": int(protocol["eval_episodes"]),
            "splits": copy.deepcopy(track["splits"])}


def _artifacts(name: str, track: dict, hand: str, engine: str, hands: dict, quick: bool) -> list[Unit]:
    """The ``select`` track's dataset and CNN for one hand and engine (nothing for the other tracks)."""
    if "dataset" not in track:
        return []
    stamp = result_stamp(engine)
    collect = {**_quick(track["dataset"], quick), "scoops": ",".join(hands[hand]["catalog"])}
    spec = {"version": UNIT_VERSION, "kind": "artifact", "what": "dataset", "track": name, "hand": hand,
            "engine": engine, "collect": collect, "stamp": stamp}
    data = Unit(spec_key(spec), "artifact", name, "dataset", hand, engine, None, spec)
    spec = {"version": UNIT_VERSION, "kind": "artifact", "what": "selector", "track": name, "hand": hand,
            "engine": engine, "dataset": data.key, "train": _quick(track["selector"], quick), "stamp": stamp}
    return [data, Unit(spec_key(spec), "artifact", name, "selector", hand, engine, None, spec, (data.key,))]


def make_plan(quick: bool = False, tracks=None, hands=None, engines=None, manifest: str | os.PathLike | None = None
              ) -> Plan:
    """Resolve the manifest into the units to run.

    Args:
        quick: the manifest's ``quick`` values (tiny budgets, two seeds, a few episodes, MuJoCo alone).
        tracks: names or a comma list (default: every track of the manifest).
        hands: names or a comma list (default: every hand of the manifest).
        engines: names or a comma list, the first trains and evaluates every row, the others are the transfer
            columns (default: the protocol's ``engine`` and ``transfer_engines``).
        manifest: another manifest file (default: the shipped one).

    Raises:
        ValueError: an unknown track, hand or engine; a bad manifest.
    """
    m = load_manifest(manifest)
    protocol = _quick(m["protocol"], quick)  # in quick mode, with the quick hyperparameter overrides
    protocol.setdefault("overrides", None)
    track_names = parse_names(tracks, list(m["tracks"]), "track") or list(m["tracks"])
    hand_names = parse_names(hands, list(m["hands"]), "hand") or list(m["hands"])
    engine_names = parse_names(engines, ENGINES, "engine") or [protocol["engine"]] + [
        e for e in protocol.get("transfer_engines") or [] if e != protocol["engine"]]
    engine = engine_names[0]
    units: list[Unit] = []
    skipped: list[dict] = []
    for name in track_names:
        track = m["tracks"][name]
        ev = _eval_spec(track, protocol, quick)
        for hand in hand_names:
            artifacts = _artifacts(name, track, hand, engine, m["hands"], quick)
            units += artifacts
            by_row: dict[str, dict[int, str]] = {}
            for row in track["rows"]:
                resolved, why = _resolved_row(row, protocol, quick, name)
                if why is not None:
                    skipped.append({"track": name, "policy": row["id"], "hand": hand, "reason": why})
                    continue
                learned = row["kind"] == "learned"
                seeds = protocol["seeds"] if learned or row.get("stochastic") else protocol["seeds"][:1]
                for seed in seeds:
                    spec = {"version": UNIT_VERSION, "kind": row["kind"], "track": name, "env_id": track["env_id"],
                            "row": resolved, "hand": hand, "engine": engine, "seed": int(seed),
                            "hand_env_kwargs": (track.get("hand_env_kwargs") or {}).get(hand, {}),
                            "train_env_kwargs": track.get("train_env_kwargs") or {},
                            "hand_scoops": m["hands"][hand], "eval": ev, "stamp": result_stamp(engine),
                            "artifacts": {a.row: a.key for a in artifacts}}
                    deps = tuple(a.key for a in artifacts)
                    match = resolved.get("budget_match")
                    if match is not None:
                        if seed not in by_row.get(match, {}):
                            raise ValueError(f"track {name}, row {row['id']}: budget_match {match!r} names no "
                                             f"earlier row with seed {seed}")
                        spec["budget_match"] = by_row[match][seed]
                        deps += (by_row[match][seed],)
                    unit = Unit(spec_key(spec), row["kind"], name, row["id"], hand, engine, int(seed), spec, deps)
                    by_row.setdefault(row["id"], {})[int(seed)] = unit.key
                    units.append(unit)
    return Plan(m, quick, protocol, engine_names, track_names, hand_names, units, skipped)


def transfer_unit(source: Unit, engine: str) -> Unit:
    """The unit that evaluates ``source``'s policy (its trained model, its reference policy, its designs) on
    another ``engine``."""
    spec = {"version": UNIT_VERSION, "kind": "transfer", "source": source.key, "source_kind": source.kind,
            "track": source.track, "row": source.row, "hand": source.hand, "engine": engine, "seed": source.seed,
            "trained_on": source.engine, "stamp": result_stamp(engine)}
    return Unit(spec_key(spec), "transfer", source.track, source.row, source.hand, engine, source.seed, spec,
                (source.key,))


def resolve_placeholders(kwargs: dict[str, Any], values: dict[str, str]) -> dict[str, Any]:
    """Env kwargs with ``"{name}"`` strings replaced by ``values[name]`` (e.g. ``{dataset}``: its folder)."""
    out = {}
    for k, v in kwargs.items():
        if isinstance(v, str) and v.startswith("{") and v.endswith("}") and v[1:-1] in values:
            v = values[v[1:-1]]
        out[k] = v
    return out
