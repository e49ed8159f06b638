"""tools/benchmark.py: each benchmark prints one JSON line whose figures
agree with what it was asked for and with each other (counts, per-frame
figures = totals / frames, an iteration's parts adding up to it), and,
where a figure is a result rather than a time, with the same computation
redone here. Timings themselves are not asserted: where their bookkeeping
is checked, the benchmark's clock is a fake one the test advances."""
import contextlib
import json
import math
import os
import subprocess
import sys
from argparse import Namespace

import pytest
import torch
from mmengine.config import Config

from projects.maprf import label_generators
from projects.maprf.datasets import BaseMapDataset
from projects.maprf.data_preparation.converters import load_rig
from projects.maprf.data_preparation.synthetic import WorldSettings
from projects.maprf.label_generators import IPMLabeler
from projects.maprf.registry import MODELS


def _figures(repo_root, *args):
    """The one JSON line a benchmark prints."""
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', *args],
        capture_output=True, text=True, check=True)
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1, proc.stdout[-2000:]
    figures = json.loads(lines[0])
    assert figures['cpu_count'] == os.cpu_count()
    return figures


def test_eval_benchmark(repo_root, benchmarks):
    """The seed and frame count asked for: the mAPs are those of the same
    generated data evaluated here, and frames per second is frames over
    the seconds."""
    figures = _figures(repo_root, 'eval', '--frames', '20', '--seed', '3')
    assert figures['benchmark'] == 'eval' and figures['frames'] == 20
    preds, gts = benchmarks.chamfer_eval.make_eval_data(20, 3)
    assert {len(p) for p in preds.values()} == {figures['preds_per_frame']}
    assert {len(g) for g in gts.values()} == {figures['gt_per_frame']}
    for dims, space in ((2, 'bev'), (3, '3d')):
        mAP = benchmarks.chamfer_eval.chamfer_ap(preds, gts, dims=dims).mAP
        assert figures[f'{space}_mAP'] == round(mAP, 4), space
        # rounded to 0.001 s and to 0.1 frames per second
        seconds = figures[f'{space}_seconds']
        assert figures[f'{space}_frames_per_second'] == pytest.approx(
            20 / seconds, rel=0.0005 / seconds + 1e-3, abs=0.05)
    assert figures['bev_mAP'] != figures['3d_mAP']  # two evaluations


def test_ipm_benchmark_per_frame_figures(benchmarks, fake_clock,
                                         monkeypatch):
    """Run here with its clock faked: reading a frame takes READ seconds,
    each labeler COSTS[its name] a frame on top of its own reading; every
    figure must be exactly its total over the frames asked for, and the
    elements those of the labels the (real) labelers made."""
    read, costs = 0.01, dict(flat=0.25, elevation_plane=0.5,
                             elevation_trajectory=0.75)
    clock = fake_clock
    reads, first = [], []
    getitem = BaseMapDataset.__getitem__

    def timed_getitem(self, index):
        clock.now += read
        reads.append(index)
        sample = getitem(self, index)
        first[:] = first or [sample]
        return sample

    monkeypatch.setattr(BaseMapDataset, '__getitem__', timed_getitem)
    runs = {}

    class TimedLabeler(IPMLabeler):
        def label_dataset(self, dataset, progress=True):
            name = ('flat' if self.mode == 'flat' else
                    f'elevation_{self.surface}')
            before = len(reads)
            labels = super().label_dataset(dataset, progress)
            clock.now += costs[name] * len(dataset)
            runs[name] = dict(frames=len(dataset), labels=labels,
                              seconds=(len(reads) - before) * read +
                              costs[name] * len(dataset))
            return labels

    monkeypatch.setattr(label_generators, 'IPMLabeler', TimedLabeler)
    figures = benchmarks.ipm_labels.bench_ipm(Namespace(frames=20, seed=0))
    assert figures['benchmark'] == 'ipm' and figures['frames'] == 20
    sample = first[0]
    height, width = sample['labels2d'][0]['semantic'].shape
    assert figures['image'] == f'{width}x{height}'
    assert figures['cameras'] == len(sample['cams'])
    assert 1 <= figures['threads'] <= os.cpu_count()
    assert figures['load_2d_labels_seconds_per_frame'] == read
    assert set(runs) == set(costs)  # the three labelers, each reported
    assert {k for k in figures if k.endswith('_seconds_per_frame')} == {
        f'{name}_seconds_per_frame' for name in runs} | {
            'load_2d_labels_seconds_per_frame'}
    for name, run in runs.items():
        assert run['frames'] == 20
        assert figures[f'{name}_seconds_per_frame'] == pytest.approx(
            run['seconds'] / 20, abs=1e-4), name
        elements = sum(map(len, run['labels'].values())) / 20
        assert elements > 1
        assert figures[f'{name}_elements_per_frame'] == round(elements, 2)


class _FakeTraining:
    """A training iteration's parts for :class:`_TrainingLoop`, each
    taking a known time on the fake clock (governor step, batch, data
    preprocessing, forward, backward, optimizer step and zeroing), and
    this process's CPU time running at 1.5 times the clock."""

    SECONDS = dict(governor=0.002, data=0.125, preprocess=0.0625,
                   forward=0.25, backward=0.5, step=0.03125, zero=0.015625)

    def __init__(self, clock):
        self.clock, self.counts = clock, dict.fromkeys(self.SECONDS, 0)
        self.data_preprocessor = lambda data, training: self._take(
            'preprocess', dict(inputs=data))

    def _take(self, part, value=None):
        self.clock.now += self.SECONDS[part]
        self.counts[part] += 1
        return value

    def times(self):  # os.times()
        cpu = 1.5 * self.clock.now
        return os.times_result((cpu / 2, cpu / 2, 0.0, 0.0, 0.0))

    def step(self):  # the governor's
        self._take('governor')

    def batches(self):
        while True:
            yield self._take('data', 'batch')

    def __call__(self, inputs, mode):  # the model
        assert mode == 'loss' and inputs == 'batch'
        return self._take('forward', dict(loss=1.0))

    def parse_losses(self, losses):
        return sum(losses.values()), losses

    optim_context = staticmethod(lambda model: contextlib.nullcontext())

    def backward(self, loss):
        self._take('backward')

    def zero_grad(self):
        self._take('zero')


def test_training_iterations_add_up(benchmarks, fake_clock, monkeypatch):
    """The train, profile and busy benchmarks' bookkeeping
    (``TrainingLoop.time``), on a fake clock: each part per iteration is
    its own time, the parts and the governor's step add up to the
    iteration, and every figure is per iteration of those asked for."""
    clock = fake_clock
    fake = _FakeTraining(clock)
    monkeypatch.setattr(benchmarks.map_model, 'os',
                        Namespace(times=fake.times))
    # no model, no data
    loop = object.__new__(benchmarks.map_model.TrainingLoop)
    optim = Namespace(optim_context=fake.optim_context,
                      backward=fake.backward, zero_grad=fake.zero_grad,
                      step=lambda: fake._take('step'))
    loop.model, loop.optim, loop.governor = fake, optim, fake
    loop.batches = fake.batches()
    figures = loop.time(6)
    assert fake.counts == dict.fromkeys(fake.SECONDS, 6)  # once each, each
    s = fake.SECONDS
    parts = dict(data=s['data'], forward=s['preprocess'] + s['forward'],
                 backward=s['backward'], optimizer=s['step'] + s['zero'])
    for name, seconds in parts.items():
        assert figures[f'{name}_seconds_per_iter'] == pytest.approx(
            seconds, abs=1e-4), name
    whole = sum(parts.values()) + s['governor']
    assert figures['seconds_per_iter'] == pytest.approx(whole, abs=1e-4)
    assert figures['cpu_seconds_per_iter'] == pytest.approx(1.5 * whole,
                                                            abs=1e-4)
    assert figures['threads'] == torch.get_num_threads()


def test_infer_benchmark(repo_root):
    """The model timed is the config's (its parameter count), on the
    default world's frames (its rig's cameras at its image size)."""
    figures = _figures(repo_root, 'infer', '--frames', '20')
    assert figures['benchmark'] == 'infer' and figures['frames'] == 20
    assert figures['checkpoint'] is None
    model = MODELS.build(Config.fromfile(figures['config']).model)
    assert figures['parameters'] == sum(p.numel() for p in
                                        model.parameters())
    world = WorldSettings()
    rig = load_rig(world.rig, world.image_scale)
    width, height = rig.sizes[0]
    assert figures['cameras'] == len(rig)
    assert figures['image'] == f'{width}x{height}'
    assert 1 <= figures['threads'] <= os.cpu_count()
    for key in ('latency_seconds_per_frame', 'batch4_seconds_per_frame'):
        assert 0 < figures[key] < math.inf


def test_world_benchmark(repo_root):
    """Two scenes, 4 frames each: the shares are of those frames, the
    percentiles in order."""
    figures = _figures(repo_root, 'world', '--frames', '2')
    assert figures['benchmark'] == 'world' and figures['scenes'] == 2
    frames = figures['frames']
    assert 0 < frames <= 4 * 2
    assert set(figures['elements_per_frame']) == {'divider', 'ped_crossing',
                                                  'boundary'}
    for count in figures['elements_per_frame'].values():
        # a mean over the 8 frames, rounded to 0.01
        assert abs(count * 8 - round(count * 8)) <= 0.04 + 1e-9
    for share, over in (('z_span_over_1m_fraction', frames),
                        ('ring_split_frame_fraction', 8)):
        assert 0 <= figures[share] <= 1
        assert abs(figures[share] * over - round(figures[share] * over)
                   ) <= 0.0005 * over + 1e-9, share
    for name in ('departure', 'boundary_lift'):
        assert 0 < figures[f'{name}_median_m'] <= figures[f'{name}_p90_m']
    assert figures['departure_p90_m'] <= figures['departure_max_m']
    assert 0 <= figures['side_gap_median_m'] <= figures['side_gap_max_m']
    assert figures['ego_slope_max'] >= 0 and figures['ego_roll_max'] >= 0


def test_round_benchmark(repo_root):
    """The match and label stages of a multi-view round: per-frame counts
    that agree with each other (every moved condition was kept) and
    labels in every frame's set, and a time for each stage."""
    figures = _figures(repo_root, 'round', '--frames', '20')
    assert figures['benchmark'] == 'round' and figures['frames'] == 20
    assert 0 < figures['moved_per_frame'] <= figures['kept_per_frame']
    assert figures['elements_per_frame'] > 0
    for key in ('match_seconds_per_frame', 'label_seconds_per_frame'):
        assert 0 < figures[key] < math.inf, key


def test_workers_benchmark(repo_root):
    """One process and two write the same label set of two scenes; a time
    for each and their ratio."""
    figures = _figures(repo_root, 'workers', '--frames', '80',
                       '--workers', '2')
    assert figures['benchmark'] == 'workers' and figures['workers'] == 2
    assert figures['scenes'] == 2 and figures['frames'] == 80
    assert figures['same_labels'] is True
    one, two = figures['seconds_per_frame_1'], figures['seconds_per_frame_2']
    assert 0 < one < math.inf and 0 < two < math.inf
    assert abs(figures['speedup'] - one / two) <= 0.005 + 1e-3 * one / two
