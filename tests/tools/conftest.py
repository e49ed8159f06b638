"""Fixtures of the tools' tests: the benchmarks of ``tools/benchmark.py``
(``tools/benchmarks/``) as a package, and a fake clock for their
bookkeeping."""
import importlib
import os.path as osp
import sys

import pytest


class FakeClock:
    """Stands for the ``time`` module in the benchmark: ``perf_counter``
    reads a clock that only the test advances (``now``, seconds)."""

    def __init__(self):
        self.now = 1000.0

    def perf_counter(self):
        return self.now

    def sleep(self, seconds):
        self.now += seconds


@pytest.fixture(scope='module')
def benchmarks(repo_root):
    """The ``tools/benchmarks/`` package (as ``tools/benchmark.py`` imports
    it, from its own folder)."""
    tools = osp.join(repo_root, 'tools')
    if tools not in sys.path:
        sys.path.insert(0, tools)
    return importlib.import_module('benchmarks')


@pytest.fixture
def fake_clock(benchmarks, monkeypatch):
    """A :class:`FakeClock` in place of the timed loops' ``time``."""
    clock = FakeClock()
    for module in (benchmarks.busy, benchmarks.chamfer_eval,
                   benchmarks.ipm_labels, benchmarks.map_model,
                   benchmarks.mc_nerf, benchmarks.synthetic_world):
        monkeypatch.setattr(module, 'time', clock)
    return clock
