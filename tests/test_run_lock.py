"""A run folder has one writer: the lock of :mod:`scoop_gym.runlock`, and every resumable command behind it.

Two ``scoop-gym evaluate`` on one ``--out`` used to both run and log every trial twice. Here a second writer
fails at once naming the first, a ``kill -9`` leaves nothing that blocks the resume (not even the killed run's
orphaned pool workers), and the commands that write resumable runs take the lock before any work.

No fixed sleeps: the tests wait for the holder's PID in its lock file, and a running ``evaluate`` is held still
with SIGSTOP while the second one tries, so neither can finish first by chance.
"""

from __future__ import annotations

import contextlib
import json
import os
import pickle
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from scoop_gym.cli import main
from scoop_gym.runlock import RunLockedError, exclusive_run, lock_path, read_holder

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="POSIX signals")

HOLDER = """
import multiprocessing, sys, time
from scoop_gym.runlock import exclusive_run

with exclusive_run(sys.argv[1], folder=sys.argv[2] == "folder"):
    # A forked child, as a process pool makes: it must not keep the lock once this process is killed.
    child = multiprocessing.get_context("fork").Process(target=time.sleep, args=(600,))
    child.start()
    print(child.pid, flush=True)
    time.sleep(600)
"""

EVALUATE = ["evaluate", "--hand", "ssg", "--scoops", "OS", "--objects", "tea_box", "--wall-angles", "0.4",
            "--workers", "2"]
TRIALS = 16  # 2 per pool task: the trial log grows while the run goes on


def _wait_for_holder(lock_file: Path, proc: subprocess.Popen, timeout: float = 120.0) -> dict:
    """The record of ``lock_file`` once it names ``proc`` (which must still be running)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        holder = read_holder(lock_file)
        if holder.get("pid") == proc.pid:
            return holder
        assert proc.poll() is None, f"the holder exited ({proc.returncode}) before taking the lock"
        time.sleep(0.01)
    raise AssertionError(f"{lock_file} never named PID {proc.pid}")


def _kill_group(proc: subprocess.Popen) -> None:
    """SIGKILL ``proc``'s session (it and whatever it forked), then reap it."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@contextlib.contextmanager
def _holder(target: Path, folder: bool):
    """A fresh interpreter holding the lock of ``target`` (and a forked child of it); yields (proc, child pid)."""
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(target), "folder" if folder else "file"],
                            stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        child = int(proc.stdout.readline())
        _wait_for_holder(lock_path(target, folder), proc)
        yield proc, child
    finally:
        _kill_group(proc)
        proc.stdout.close()


def _lines(log: Path) -> list[str]:
    """The whole lines of ``log`` (a kill may leave a torn last one)."""
    text = log.read_text() if log.exists() else ""
    return text[:text.rfind("\n") + 1].splitlines()


def _keys(log: Path) -> list[str]:
    return [json.loads(line)["key"] for line in _lines(log)]


# -- the lock --------------------------------------------------------------------------------------------------


def test_the_lock_file_of_a_folder_is_inside_it_and_of_a_file_beside_it(tmp_path):
    assert lock_path(tmp_path / "run") == tmp_path / "run" / ".lock"
    assert lock_path(tmp_path / "results.json", folder=False) == tmp_path / "results.json.lock"


@pytest.mark.parametrize("folder", [True, False], ids=["folder", "file"])
def test_a_second_writer_in_another_process_fails_at_once_naming_the_path_and_the_holder(tmp_path, folder):
    target = tmp_path / ("run" if folder else "results.json")
    with _holder(target, folder) as (proc, _):
        start = time.monotonic()
        with pytest.raises(RunLockedError) as err, exclusive_run(target, folder=folder):
            pytest.fail("a second writer got the lock")
        assert time.monotonic() - start < 2.0  # at once: the holder's record was there, nothing waited for it
    assert err.value.pid == proc.pid and err.value.target == target
    message = str(err.value)
    assert str(target) in message and f"PID {proc.pid}" in message
    assert str(target) in err.value.holder["command"]  # its command line, as the OS has it
    assert isinstance(err.value, RuntimeError)


def test_a_killed_holder_blocks_nothing_not_even_through_its_forked_child(tmp_path):
    target = tmp_path / "run"
    with _holder(target, folder=True) as (proc, child):
        os.kill(proc.pid, signal.SIGKILL)  # the holder alone: its child lives on, as a killed run's pool workers
        proc.wait()
        assert _alive(child)
        assert read_holder(target / ".lock")["pid"] == proc.pid  # a dead holder's record is all that is left
        with exclusive_run(target) as lock_file:
            assert read_holder(lock_file)["pid"] == os.getpid()


def test_the_lock_is_released_emptied_and_exclusive_within_one_process_too(tmp_path):
    with exclusive_run(tmp_path) as lock_file:
        assert read_holder(lock_file)["pid"] == os.getpid()
        with pytest.raises(RunLockedError, match=f"PID {os.getpid()}") as err, exclusive_run(tmp_path):
            pass
    assert lock_file.read_text() == ""  # an idle lock file names nobody
    again = pickle.loads(pickle.dumps(err.value))
    assert str(again) == str(err.value) and again.pid == os.getpid()
    with exclusive_run(tmp_path):  # released: the next writer gets it
        pass


# -- the commands ----------------------------------------------------------------------------------------------


@pytest.fixture
def experiment_args(tmp_path):
    """``experiment`` arguments: an untrained selector and datasets (as in test_cli_commands.py)."""
    pytest.importorskip("torch")
    from fake_datasets import write_dataset
    from scoop_gym.agents.selector.model import VoxNet
    from scoop_gym.agents.selector.train import save_checkpoint

    model = save_checkpoint(tmp_path / "selector.pt", VoxNet(2), {"scoop_names": ["1C", "OS"], "hand": "ssg"})
    train = write_dataset(tmp_path / "train", ["1C", "OS"], [("drink_can", [1, 0]), ("tea_box", [0, 1])], trials=5)
    test = write_dataset(tmp_path / "novel", ["1C", "OS"], [("novel_box", [3, 2])], trials=5)
    return ["--model", str(model), "--train", str(train), "--test", str(test)]


COMMANDS = {  # argv (in tmp_path), the run folder or file it locks (folder?), a file its work would write
    "evaluate": ([*EVALUATE, "--trials", "1", "--out", "ev/results.json"], ("ev/results.json", False),
                 "ev/results.trials.jsonl"),
    "design": (["design", "--hand", "ssg", "--method", "ga", "--objects", "tea_box", "--orientations", "1",
                "--out", "run"],
               ("run", True), "run/designs.jsonl"),
    "cluster": (["cluster", "run"], ("run/catalog", True), "run/catalog/catalog.json"),
    "fidelity": (["fidelity", "run"], ("run/fidelity", True), "run/fidelity/trials.jsonl"),
    "collect": (["collect", "--hand", "ssg", "--objects", "tea_box", "--out", "data"], ("data", True),
                "data/entries.jsonl"),
    "experiment": (["experiment", "3"], ("novel/exp3", True), "novel/exp3/report.md"),
    "pipeline": (["pipeline", "--quick", "--out", "pipe"], ("pipe/design", True), "pipe/design/designs.jsonl"),
    "validate": (["validate", "--what", "engines", "--hands", "ssg", "--objects", "tea_box", "--out",
                  "eng/engines.json"], ("eng/trials", True), "eng/engines.md"),
}


@pytest.mark.parametrize("command", COMMANDS)
def test_every_resumable_command_refuses_a_locked_run_before_any_work(command, tmp_path, monkeypatch, capsys,
                                                                     request):
    argv, (locked, folder), written = COMMANDS[command]
    monkeypatch.chdir(tmp_path)
    Path("run").mkdir()  # a design run for cluster and fidelity (they lock only beside a run that exists)
    if command == "experiment":
        argv = [*argv, *request.getfixturevalue("experiment_args")]
    with exclusive_run(tmp_path / locked, folder=folder):  # another writer: this process, on its own fd
        assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("scoop-gym: error: ") and f"PID {os.getpid()}" in err
    assert f"{Path(locked)} is being written by another run" in err
    assert not Path(written).exists()


def _evaluate(out: Path, **popen) -> subprocess.Popen:
    cmd = [sys.executable, "-m", "scoop_gym.cli", *EVALUATE, "--trials", str(TRIALS), "--out", str(out)]
    return subprocess.Popen(cmd, text=True, start_new_session=True, **popen)


def test_a_second_evaluate_on_the_same_out_fails_at_once_and_the_first_logs_each_trial_once(tmp_path):
    out = tmp_path / "run" / "results.json"
    log = out.with_name("results.trials.jsonl")
    first = _evaluate(out, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        _wait_for_holder(lock_path(out, folder=False), first)
        os.kill(first.pid, signal.SIGSTOP)  # held still with its lock: it cannot finish before the second tries
        logged = _lines(log)
        second = _evaluate(out, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        _, err = second.communicate(timeout=120)
        assert second.returncode == 2, err
        assert "scoop-gym: error:" in err and str(out) in err and f"PID {first.pid}" in err
        assert _lines(log) == logged  # the second ran no trial
        os.kill(first.pid, signal.SIGCONT)
        assert first.wait(timeout=300) == 0
    finally:
        _kill_group(first)
    keys = _keys(log)
    assert len(keys) == len(set(keys)) == TRIALS
    assert json.loads(out.read_text())[0]["trials"] == TRIALS
    assert read_holder(lock_path(out, folder=False)) == {}  # released


def test_a_killed_evaluate_resumes_at_once_losing_and_repeating_no_trial(tmp_path):
    out = tmp_path / "run" / "results.json"
    log = out.with_name("results.trials.jsonl")
    first = _evaluate(out, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while len(_lines(log)) < 2 and first.poll() is None and time.monotonic() < deadline:
            time.sleep(0.01)
        os.kill(first.pid, signal.SIGSTOP)  # nothing more gets logged between counting and the kill
        assert first.poll() is None, "the run finished before it could be killed"
        at_kill = _lines(log)
        assert 2 <= len(at_kill) < TRIALS
        os.kill(first.pid, signal.SIGKILL)  # the main process only: its pool workers are orphaned, still alive
        first.wait()
        resumed = subprocess.run([sys.executable, "-m", "scoop_gym.cli", *EVALUATE, "--trials", str(TRIALS),
                                  "--out", str(out)], capture_output=True, text=True, timeout=300)
        assert resumed.returncode == 0, resumed.stderr
    finally:
        _kill_group(first)
    assert _lines(log)[:len(at_kill)] == at_kill  # nothing logged before the kill was lost or rewritten
    keys = _keys(log)
    assert len(keys) == len(set(keys)) == TRIALS
    assert json.loads(out.read_text())[0]["trials"] == TRIALS
