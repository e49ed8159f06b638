"""Fixtures of the tools' tests: ``tools/benchmark.py`` as a module, and a
fake clock for its bookkeeping."""
import importlib.util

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
def benchmark(repo_root):
    """tools/benchmark.py as a module."""
    spec = importlib.util.spec_from_file_location(
        'benchmark_tool', f'{repo_root}/tools/benchmark.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def fake_clock(benchmark, monkeypatch):
    """A :class:`FakeClock` in place of the benchmark's ``time``."""
    clock = FakeClock()
    monkeypatch.setattr(benchmark, 'time', clock)
    return clock
