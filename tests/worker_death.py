"""Helpers for the tests of a worker process that dies mid-run (process pool and Ray)."""

from __future__ import annotations

import json
import os
import signal
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import scoop_gym.trials as trials
import scoop_gym.trials.run as trial_run
from scoop_gym.objects import resolve_objects


@dataclass(frozen=True)
class DieOnce:
    """``fn``, except that its first call, in whichever process, kills that process (SIGKILL).

    ``marker`` is created atomically by that first call and holds the killed process's id.
    """

    fn: Callable
    marker: Path

    def __call__(self, *args, **kwargs):
        try:
            fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
        except FileExistsError:
            return self.fn(*args, **kwargs)
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        os.kill(os.getpid(), signal.SIGKILL)


def always_die(task):
    """A task whose every run kills its process."""
    os.kill(os.getpid(), signal.SIGKILL)


def was_killed(marker: Path) -> bool:
    """Whether the process named in ``marker`` is gone (not this one)."""
    pid = int(marker.read_text())
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


def check_trials_logged_once_despite_a_dead_worker(tmp_path: Path, monkeypatch, patch: str, backend: str) -> None:
    """Four trials through ``run_logged`` on 2 workers while ``scoop_gym.trials.run.<patch>`` kills its first caller:
    the outcomes are those of a serial run, every trial is logged exactly once, and a rerun resumes with nothing to
    do. ``patch`` is what the backend's workers call through this process's module: ``run_one`` for Ray (sent by
    value), ``_env_for`` for the forked pool (which sends ``run_one`` by reference)."""
    specs = [trials.TrialSpec("ssg", "OS", None, obj, 3 + k, 0.4, None)
             for obj in resolve_objects("tea_box,drink_can") for k in range(2)]
    expected = trials.run_specs(specs, workers=1)
    marker = tmp_path / "killed"
    monkeypatch.setattr(trial_run, patch, DieOnce(getattr(trial_run, patch), marker))
    log = tmp_path / "trials.jsonl"
    outcomes = trials.run_logged(specs, log, workers=2, backend=backend)
    assert was_killed(marker)  # one worker died, its trials ran again
    assert outcomes == expected
    lines = log.read_text().splitlines()
    assert len(lines) == len(specs)  # every trial logged once: none lost, none twice
    assert sorted(json.loads(line)["key"] for line in lines) == sorted(s.key() for s in specs)
    assert trials.run_logged(specs, log, workers=2, backend=backend) == expected  # resumed: nothing to run
    assert len(log.read_text().splitlines()) == len(specs) and len(trials.read_log(log)) == len(specs)
