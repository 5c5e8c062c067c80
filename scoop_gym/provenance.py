"""Which dependency set produced a result: the identity stored beside the physics version.

Every stored result (trial-log keys, datasets, design runs, pose caches, bench output, fingerprints) records
:func:`dependency_set_id`: a short hash of the exact versions of every installed distribution. Installed from
the committed lock (``make test`` / ``make run``), it equals :func:`lock_id` of ``requirements.lock``, so a
stored result names the lock it came from; in any other environment it names that environment, and results of
two dependency sets are never mixed silently (a resume with another set runs again instead of reusing).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import re
from pathlib import Path

LOCK_FILE = Path(__file__).resolve().parents[1] / "requirements.lock"
"""The committed lock of a source checkout (absent from a wheel install)."""

_EXCLUDED = frozenset({"scoop-gym", "pip"})  # the project itself, and the installer (never imported)
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)")


def normalize(name: str) -> str:
    """A distribution name as PEP 503 compares them (``Foo_Bar.baz`` → ``foo-bar-baz``)."""
    return re.sub(r"[-_.]+", "-", name).lower()


def set_id(pins: dict[str, str]) -> str:
    """12 hex digits identifying a set of ``{name: version}`` pins (names normalized, order-free)."""
    lines = sorted(f"{normalize(n)}=={v}" for n, v in pins.items() if normalize(n) not in _EXCLUDED)
    return hashlib.sha256("\n".join(lines).encode()).hexdigest()[:12]


@functools.lru_cache(maxsize=1)
def installed_versions() -> dict[str, str]:
    """``{normalized name: version}`` of every distribution installed in this interpreter, but pip and scoop_gym."""
    found: dict[str, str] = {}
    for dist in importlib.metadata.distributions():
        name = dist.metadata["Name"]
        if name and normalize(name) not in _EXCLUDED:
            found.setdefault(normalize(name), dist.version)  # the first on sys.path is the one imported
    return found


def dependency_set_id() -> str:
    """Identity of the installed dependency set (:func:`set_id` of :func:`installed_versions`)."""
    return set_id(installed_versions())


def read_lock(path: str | os.PathLike = LOCK_FILE) -> dict[str, str]:
    """``{normalized name: version}`` of the ``name==version`` lines of a requirements lock.

    Raises:
        OSError: the file cannot be read.
    """
    pins: dict[str, str] = {}
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        match = _PIN.match(line)
        if match:
            pins[normalize(match[1])] = match[2]
    return pins


def lock_id(path: str | os.PathLike = LOCK_FILE) -> str:
    """Identity of the set a lock pins; equal to :func:`dependency_set_id` when installed from it."""
    return set_id(read_lock(path))


def lock_drift(path: str | os.PathLike = LOCK_FILE) -> dict[str, tuple[str | None, str | None]]:
    """``{name: (locked, installed)}`` for every distribution whose installed version differs from the lock.

    ``None`` on the left: installed but not in the lock; on the right: locked but not installed. An empty dict
    means this environment is the lock exactly.
    """
    locked, installed = read_lock(path), installed_versions()
    return {
        name: (locked.get(name), installed.get(name))
        for name in sorted(locked.keys() | installed.keys())
        if locked.get(name) != installed.get(name)
    }


UNRECORDED = "unrecorded"
"""The dependency set assumed for results stored before it was recorded: it matches no environment."""

LEGACY_STAMP = {"physics_version": 1, "dependencies": UNRECORDED}
"""What a stored result without those fields is taken to be (``jsonl.pin_settings``' ``legacy``)."""


def result_stamp(engine: str = "pybullet") -> dict[str, int | str]:
    """What every stored result records of the code and environment that made it.

    ``{"physics_version": PHYSICS_VERSION, "dependencies": dependency_set_id()}``, and for results of the MuJoCo
    engine ``"mujoco_model_version"`` too: a resume, a cache or a comparison with another stamp runs again (or
    refuses) instead of mixing.
    """
    from scoop_gym.sim.settings import MUJOCO_MODEL_VERSION, PHYSICS_VERSION

    stamp: dict[str, int | str] = {"physics_version": PHYSICS_VERSION, "dependencies": dependency_set_id()}
    if engine == "mujoco":
        stamp["mujoco_model_version"] = MUJOCO_MODEL_VERSION
    return stamp


def describe() -> dict[str, str | bool | None]:
    """What a stored result records: ``{"dependencies": id, "lock": id or None, "locked": bool or None}``.

    ``lock`` and ``locked`` are None where no lock file is at hand (a wheel install).
    """
    deps = dependency_set_id()
    try:
        lock = lock_id()
    except OSError:
        return {"dependencies": deps, "lock": None, "locked": None}
    return {"dependencies": deps, "lock": lock, "locked": deps == lock}

