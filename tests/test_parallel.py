"""The local process pool: results by index, and a worker that dies costs a retry, not the run."""

from __future__ import annotations

import math
from concurrent.futures.process import BrokenProcessPool

import pytest
import scoop_gym.agents.selector.collect as collect_module
from scoop_gym.agents.selector.collect import CollectSettings, collect
from scoop_gym.agents.selector.data import ENTRIES_FILE, read_entries
from worker_death import DieOnce, always_die, check_trials_logged_once_despite_a_dead_worker, was_killed

from scoop_gym.parallel import run_tasks


def test_results_come_back_by_index_from_any_chunking():
    tasks = [-i for i in range(11)]
    for chunk in (1, 3, 8):
        assert sorted(run_tasks(abs, tasks, workers=2, chunk=chunk)) == [(i, i) for i in range(11)]


def test_a_dead_worker_loses_and_repeats_no_result_of_a_chunk(tmp_path):
    marker = tmp_path / "killed"
    with pytest.warns(RuntimeWarning, match="a pool worker died"):
        results = list(run_tasks(DieOnce(abs, marker), [-i for i in range(10)], workers=2, chunk=3))
    assert was_killed(marker)
    assert sorted(results) == [(i, i) for i in range(10)]  # every index once


def test_a_worker_that_always_dies_raises_after_the_retries():
    with pytest.warns(RuntimeWarning, match=r"retry 1 of 1"), pytest.raises(BrokenProcessPool):
        list(run_tasks(always_die, [1, 2, 3], workers=2, retries=1))


def test_an_exception_of_the_task_is_passed_on_not_retried():
    with pytest.raises(ValueError, match="math domain error"):
        list(run_tasks(math.sqrt, [4.0, -1.0, 9.0], workers=2))


def test_a_dead_worker_is_retried_and_its_trials_logged_once(tmp_path, monkeypatch):
    with pytest.warns(RuntimeWarning, match="a pool worker died"):
        check_trials_logged_once_despite_a_dead_worker(tmp_path, monkeypatch, "_env_for", "process")


def test_collect_survives_a_dead_worker(tmp_path, monkeypatch):
    settings = CollectSettings(hand="ssg", scoops="OS,1A", objects="drink_can,tea_box", entries_per_object=1,
                               trials=1, augment=1)
    assert collect(settings, tmp_path / "clean", workers=2) == 2
    marker = tmp_path / "killed"
    monkeypatch.setattr(collect_module, "measure_entry", DieOnce(collect_module.measure_entry, marker))
    with pytest.warns(RuntimeWarning, match="a pool worker died"):
        assert collect(settings, tmp_path / "killed-run", workers=2) == 2
    assert was_killed(marker)

    def by_key(folder):
        return sorted(read_entries(folder / ENTRIES_FILE), key=lambda row: row["key"])

    assert by_key(tmp_path / "killed-run") == by_key(tmp_path / "clean")
