"""ThreadGovernor: torch's thread count follows the cores that other
processes use, measured from a (here generated) /proc/stat."""
import os
import threading

import pytest
from fake_machine import HZ, FakeMachine, write_stat

from projects.maprf.utils.thread_governor import (ThreadGovernor,
                                                  busy_seconds, governed,
                                                  process_cpus,
                                                  threads_for_load)


@pytest.mark.parametrize('others, cores, max_threads, expected', [
    (0.0, 2, 2, 2), (0.3, 2, 2, 2), (0.8, 2, 2, 1), (1.0, 2, 2, 1),
    (3.0, 2, 2, 1), (1.0, 8, 8, 7), (2.6, 8, 8, 5), (0.0, 8, 4, 4)])
def test_threads_for_load(others, cores, max_threads, expected):
    assert threads_for_load(others, cores, max_threads) == expected


def test_busy_seconds_counts_the_given_cores_without_idle(tmp_path):
    stat = tmp_path / 'stat'
    write_stat(stat, [300, 500, 7000])
    assert busy_seconds([0, 1], str(stat)) == pytest.approx(800 / HZ)
    assert busy_seconds([2], str(stat)) == pytest.approx(7000 / HZ)


def test_busy_seconds_is_none_without_the_file(tmp_path):
    assert busy_seconds([0], str(tmp_path / 'no_stat')) is None


def test_governor_follows_a_competing_process(tmp_path, monkeypatch):
    machine = FakeMachine(tmp_path, monkeypatch)
    governor = ThreadGovernor(interval=1.0, stat=str(machine.stat))
    assert governor.max_threads == 2
    assert governor.step() == 2  # first measurement: nothing to compare
    machine.run(1.0, own_cores=2.0, other_cores=0.0)
    assert governor.step() == 2  # alone
    machine.run(1.0, own_cores=1.2, other_cores=0.8)
    assert governor.step() == 1  # a competing process appeared
    machine.run(0.5, own_cores=1.0, other_cores=1.0)
    assert governor.step() == 1  # within the interval: not measured
    machine.run(0.5, own_cores=1.0, other_cores=1.0)
    assert governor.step() == 1  # still there
    machine.run(1.0, own_cores=1.0, other_cores=0.0)
    assert governor.step() == 2  # gone: both cores again
    assert machine.calls == [1, 2]


def test_governor_never_exceeds_its_maximum(tmp_path, monkeypatch):
    machine = FakeMachine(tmp_path, monkeypatch, threads=1)
    governor = ThreadGovernor(stat=str(machine.stat))
    assert governor.max_threads == 1  # e.g. OMP_NUM_THREADS=1
    governor.step()
    machine.run(2.0, own_cores=1.0, other_cores=0.0)
    assert governor.step() == 1 and machine.calls == []


def test_governor_does_nothing_without_proc_stat(tmp_path, monkeypatch):
    machine = FakeMachine(tmp_path, monkeypatch)
    governor = ThreadGovernor(stat=str(tmp_path / 'no_stat'))
    for _ in range(3):
        machine.run(2.0, own_cores=0.5, other_cores=2.0)
        assert governor.step() == 2
    assert machine.calls == []


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason='needs 2 cores')
def test_governor_counts_the_cores_of_every_thread():
    # OMP_PROC_BIND binds the main thread to one core and torch's other
    # threads to the others: the process still has all of them
    cores = os.sched_getaffinity(0)
    started, stop = threading.Event(), threading.Event()
    worker = threading.Thread(target=lambda: (started.set(), stop.wait()))
    worker.start()
    started.wait()
    try:
        os.sched_setaffinity(0, {min(cores)})
        assert process_cpus() == cores
        assert ThreadGovernor().cpus == sorted(cores)
    finally:
        os.sched_setaffinity(0, cores)
        stop.set()
        worker.join()


def test_process_cpus_without_the_task_folder(tmp_path):
    assert process_cpus(str(tmp_path / 'no_tasks')) == \
        os.sched_getaffinity(0)


def test_governed_steps_before_each_item():
    steps = []

    class Governor:
        def step(self):
            steps.append(len(seen))

    seen = []
    for item in governed(iter('abc'), Governor()):
        seen.append(item)
    assert seen == list('abc')
    assert steps == [0, 1, 2]  # each step before the loop's body
    assert list(governed(range(3))) == [0, 1, 2]  # no governor
