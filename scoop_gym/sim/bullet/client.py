"""PyBullet itself, imported once for the package and quietly, and the clients a world owns.

PyBullet prints a build banner to standard error when imported, and an ``argv[0]=`` line to standard output
when a DIRECT client connects, both from C, where they would mix with a command's own output (tables, progress
bars). :func:`quiet_output` keeps C-level output off those streams.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator


def _flush_c_stdio() -> None:
    """Flush C's stdio buffers: piped, stdout is block-buffered, and what C printed would reach the real
    stdout at exit, after it is restored."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):  # no C library to ask (e.g. an unusual platform)
        pass


@contextlib.contextmanager
def quiet_output(fds: tuple[int, ...] = (1,)) -> Iterator[None]:
    """Send C-level writes to the file descriptors ``fds`` (1: standard output, 2: standard error) to the null
    device, then restore them."""
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved = [os.dup(fd) for fd in fds]
    except (AttributeError, OSError, ValueError):  # no real file descriptors (e.g. a notebook)
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in fds:
            os.dup2(devnull, fd)
        yield
    finally:
        _flush_c_stdio()
        for fd, copy in zip(fds, saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with quiet_output((1, 2)):
    import pybullet  # noqa: E402  (its build banner goes to the null device; a failed import still raises)
from pybullet_utils.bullet_client import BulletClient  # noqa: E402


def connect(gui: bool = False) -> BulletClient:
    """A new client of its own (never the global connection): a GUI window or a headless DIRECT server."""
    if gui:
        return BulletClient(connection_mode=pybullet.GUI)
    with quiet_output():
        return BulletClient(connection_mode=pybullet.DIRECT)


__all__ = ["BulletClient", "connect", "pybullet", "quiet_output"]
