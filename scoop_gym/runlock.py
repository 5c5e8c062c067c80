"""One writer per run: an OS advisory lock that a resumable command holds on its run folder or output file.

Every long command appends to resumable logs (a design run's ``designs.jsonl``, ``evaluate``'s trial log, a
dataset's ``entries.jsonl``). Two copies of one command started on the same output would both append every row,
so :func:`exclusive_run` makes the second one fail at once, naming the first, instead.

The lock rule (:func:`lock_path`):

* a run folder ``FOLDER`` is locked through ``FOLDER/.lock``;
* a file output ``PATH`` (``evaluate``'s ``results.json``, whose trial log lies beside it) is locked through
  ``PATH.lock`` beside it (``results.json.lock``).

The lock is the OS's (``fcntl.flock`` on POSIX, ``msvcrt.locking`` on Windows), not the file's existence: the
OS drops it when its process ends, however it ends, so a ``kill -9`` leaves nothing that blocks the resume. The
lock file stays behind; while held it holds the writer's PID, host, start time and command line (JSON), which
is what the second writer's error names; it is emptied on release. Process-pool workers forked while the lock
is held do not keep it: an orphaned worker of a killed run blocks no resume. Advisory: only writers that take
the lock are kept out (every ``scoop-gym`` command that writes a resumable run; not the library functions).
On a network file system the lock is as good as the server's ``flock`` support.
"""

from __future__ import annotations

import contextlib
import datetime
import errno
import json
import os
import shlex
import socket
import sys
import time
import warnings
from collections.abc import Iterator
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows
    fcntl = None
    import msvcrt

FOLDER_LOCK_NAME = ".lock"
"""The lock file of a run folder, inside it."""

FILE_LOCK_SUFFIX = ".lock"
"""Appended to a file output's name for its lock file, beside it."""

_HOLDER_BYTES = 64 * 1024  # far more than a holder record: the whole record is read in one call
_WINDOWS_LOCK_OFFSET = 1 << 20  # msvcrt locks block reads of the bytes they cover: lock one past the record
_HELD: set[int] = set()  # fds of the locks this process holds, closed in forked children


class RunLockedError(RuntimeError):
    """Another process holds the lock of a run folder or output file.

    Attributes:
        target: the run folder or output file that was to be written.
        lock_file: its lock file.
        holder: what the holder wrote into the lock file (``pid``, ``host``, ``since``, ``command``); empty when
            it had not written it (yet) within the wait.
    """

    def __init__(self, target: Path, lock_file: Path, holder: dict):
        self.target, self.lock_file, self.holder = target, lock_file, holder
        pid, command = holder.get("pid"), holder.get("command")
        who = f"PID {pid}" if pid is not None else "a process that has not written its PID"
        if holder.get("host") and holder["host"] != socket.gethostname():
            who += f" on {holder['host']}"
        if command:
            who += f" ({command})"
        if holder.get("since"):
            who += f", since {holder['since']}"
        super().__init__(f"{target} is being written by another run: {who}; wait for it to finish or stop it, "
                         f"then run the command again to resume (lock: {lock_file})")

    def __reduce__(self):  # picklable (a pool or Ray may carry it): rebuilt from its fields, not its message
        return type(self), (self.target, self.lock_file, self.holder)

    @property
    def pid(self) -> int | None:
        """The holder's process id, if it wrote one."""
        return self.holder.get("pid")


def lock_path(path: str | os.PathLike, folder: bool = True) -> Path:
    """The lock file of the run folder ``path`` (``path/.lock``), or of the file output ``path`` (``path.lock``).

    Args:
        path: a run folder, or a file output with ``folder=False``.
        folder: whether ``path`` is a folder. Stated, not guessed from the disk, so a run's first start (no
            folder yet) and its resume agree on the lock file.
    """
    path = Path(path)
    return path / FOLDER_LOCK_NAME if folder else path.with_name(path.name + FILE_LOCK_SUFFIX)


def read_holder(lock_file: str | os.PathLike) -> dict:
    """The record in ``lock_file``; empty for a missing or released (emptied) lock file.

    For tests and messages only: the OS lock, not this record, decides who may write (a killed holder's record
    stays until the next writer replaces it).
    """
    try:
        with open(lock_file, "rb") as fh:
            return _parse(fh.read(_HOLDER_BYTES))
    except OSError:
        return {}


@contextlib.contextmanager
def exclusive_run(path: str | os.PathLike, folder: bool = True, wait: float = 1.0) -> Iterator[Path]:
    """Hold the lock of the run folder or file output ``path`` while the block runs; yields the lock file.

    Creates the lock file's folder (the run folder itself, or the output's parent) if needed. Never blocks
    waiting for another writer: a held lock raises at once. The holder's record is written right after the
    lock is taken, so for up to ``wait`` seconds a second writer re-reads it (and retries the lock, in case the
    holder is just letting go) to name the holder in its error.

    Args:
        path: the run folder, or the file output with ``folder=False`` (see :func:`lock_path`).
        folder: whether ``path`` is a folder.
        wait: seconds to wait for a holder's record (not for the lock).

    Raises:
        RunLockedError: another process (or another ``exclusive_run`` of this one) holds the lock.
        OSError: the lock file cannot be created or opened.
    """
    target = Path(path)
    lock_file = lock_path(target, folder)
    lock_file.parent.mkdir(parents=True, exist_ok=True)
    # No O_TRUNC: opening must not wipe a holder's record before we know whether we may write.
    fd = os.open(lock_file, os.O_RDWR | os.O_CREAT | getattr(os, "O_BINARY", 0), 0o644)
    owner = os.getpid()
    try:
        if not _acquire(fd, target, lock_file, wait):
            yield lock_file
            return
        _HELD.add(fd)
        try:
            _write_record(fd, {"pid": owner, "host": socket.gethostname(),
                               "since": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
                               "command": _command_line()})
            yield lock_file
        finally:
            # A forked child leaving the block holds no lock: its copy of fd is closed, the number maybe reused.
            if os.getpid() == owner:
                _HELD.discard(fd)
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, 0)  # an idle lock file names nobody
                _unlock(fd)
    finally:
        if os.getpid() == owner:
            os.close(fd)


def _acquire(fd: int, target: Path, lock_file: Path, wait: float) -> bool:
    """Take the lock on ``fd``: True when held, False on a file system without locks; else RunLockedError."""
    deadline = time.monotonic() + wait
    while True:
        try:
            if _try_lock(fd):
                return True
        except OSError as exc:
            if exc.errno not in (errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS):
                raise
            # A file system without locks: run as before the lock existed rather than refuse every run.
            warnings.warn(f"{lock_file}: this file system has no file locks; a second writer of {target} "
                          "would not be stopped", RuntimeWarning, stacklevel=4)
            return False
        holder = _parse(_read_at_start(fd))
        if holder or time.monotonic() >= deadline:
            raise RunLockedError(target, lock_file, holder)
        time.sleep(0.01)  # the holder has the lock but has not written its record yet


def _try_lock(fd: int) -> bool:
    """Take the lock on ``fd`` without waiting; False when another open file holds it."""
    if fcntl is not None:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        return True
    os.lseek(fd, _WINDOWS_LOCK_OFFSET, os.SEEK_SET)
    try:
        msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
    except OSError as exc:
        if exc.errno in (errno.EACCES, errno.EDEADLK):
            return False
        raise
    return True


def _unlock(fd: int) -> None:
    if fcntl is not None:
        fcntl.flock(fd, fcntl.LOCK_UN)
        return
    with contextlib.suppress(OSError):  # Windows also drops it when the file is closed
        os.lseek(fd, _WINDOWS_LOCK_OFFSET, os.SEEK_SET)
        msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)


def _read_at_start(fd: int) -> bytes:
    if hasattr(os, "pread"):
        return os.pread(fd, _HOLDER_BYTES, 0)
    os.lseek(fd, 0, os.SEEK_SET)
    return os.read(fd, _HOLDER_BYTES)


def _write_record(fd: int, record: dict) -> None:
    data = (json.dumps(record) + "\n").encode()
    os.ftruncate(fd, 0)
    # One write call: a reader sees the empty file or the whole record (it retries on a partial one).
    if hasattr(os, "pwrite"):
        os.pwrite(fd, data, 0)
    else:
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, data)


def _parse(data: bytes) -> dict:
    """The holder's record, or empty for an empty, partial or foreign file."""
    try:
        record = json.loads(data.decode())
    except ValueError:  # JSONDecodeError and UnicodeDecodeError
        return {}
    return record if isinstance(record, dict) and "pid" in record else {}


def _command_line() -> str:
    """This process's command line as ``ps`` shows it (psutil), else ``sys.argv``."""
    try:
        import psutil

        argv = psutil.Process().cmdline()
    except Exception:  # psutil missing, or the OS refuses: the record is informative only
        argv = []
    return shlex.join(argv or [sys.executable, *sys.argv])


def _close_held_in_child() -> None:
    # A forked child shares the parent's open lock file, so the lock would outlive a killed parent in its
    # orphaned pool workers. Closing the child's copy (never LOCK_UN, which would free the parent's) drops it.
    for fd in _HELD:
        with contextlib.suppress(OSError):
            os.close(fd)
    _HELD.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_close_held_in_child)
