"""Helpers for the tests of a worker process that dies mid-run (process pool and Ray)."""

from __future__ import annotations

import os
import signal
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path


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
