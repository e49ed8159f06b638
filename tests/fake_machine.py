"""A fake 2-core machine behind the thread governor, for its tests and its
hook's: a generated /proc/stat, a clock, this process's CPU time and
torch's thread count, all advanced or recorded by the test."""
import os

import torch

from projects.maprf.utils import thread_governor

HZ = os.sysconf('SC_CLK_TCK')


def write_stat(path, busy_ticks, idle_ticks=1000):
    """A /proc/stat whose cores 0.. have ``busy_ticks`` busy ticks each,
    spread over user, nice, system, irq, softirq and steal, beside idle
    and iowait ticks that must not count."""
    lines = ['cpu  1 2 3 4 5 6 7 8 0 0\n']
    for i, busy in enumerate(busy_ticks):
        user, rest = busy - 10, 2
        lines.append(f'cpu{i} {user} {rest} {rest} {idle_ticks} 50 {rest} '
                     f'{rest} {rest} 0 0\n')
    lines.append('intr 12345 0 0\nctxt 999\n')
    path.write_text(''.join(lines))


class FakeMachine:
    """A fake 2-core machine: the clock, this process's CPU time and the
    cores' busy ticks advance as a test says; torch's thread count is
    recorded instead of set."""

    def __init__(self, tmp_path, monkeypatch, threads=2):
        self.stat = tmp_path / 'stat'
        self.now, self.own, self.busy = 0.0, 0.0, 0
        self.threads, self.calls = threads, []
        monkeypatch.setattr(thread_governor.time, 'monotonic',
                            lambda: self.now)
        monkeypatch.setattr(thread_governor, '_own_seconds',
                            lambda: self.own)
        monkeypatch.setattr(thread_governor.os, 'sched_getaffinity',
                            lambda pid: {0, 1})
        monkeypatch.setattr(torch, 'get_num_threads', lambda: self.threads)
        monkeypatch.setattr(torch, 'set_num_threads', self._set)
        self._write()

    def _set(self, n):
        self.threads = n
        self.calls.append(n)

    def _write(self):
        write_stat(self.stat, [self.busy // 2 + 10, self.busy // 2 + 10])

    def run(self, seconds, own_cores, other_cores):
        """``seconds`` pass with this process on ``own_cores`` and other
        processes on ``other_cores``."""
        self.now += seconds
        self.own += own_cores * seconds
        self.busy += round((own_cores + other_cores) * seconds * HZ)
        self._write()
