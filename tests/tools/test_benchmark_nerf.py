"""tools/benchmark.py nerf and busy --stage nerf: one JSON line of the
MC-NeRF's speed, its figures consistent with each other and with the
self-training section they were asked for; and the busy stage's
bookkeeping (steps run per iteration asked for), on a fake clock."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import torch
from mmengine.config import Config

from projects.maprf.self_training import (NeRFTrainSettings,
                                          SelfTrainingSettings)
from projects.maprf.self_training.stages import nerf_training
from projects.maprf.structures import LabelledRays, MapElements, MapPrediction


def _figures(repo_root, *args):
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/benchmark.py', *args],
        capture_output=True, text=True, check=True)
    lines = proc.stdout.strip().splitlines()
    assert len(lines) == 1, proc.stdout[-2000:]
    return json.loads(lines[0])


def _rounded_ratio(a, b, digits):
    """The tolerance of a / b for a and b rounded to ``digits``."""
    half = 0.5 * 10**-digits
    return a / b * (half / a + half / b)


def test_nerf_benchmark_prints_one_json_line(repo_root):
    figures = _figures(repo_root, 'nerf', '--frames', '20')
    assert figures['benchmark'] == 'nerf' and figures['frames'] == 20
    spec = SelfTrainingSettings.from_config(
        Config.fromfile(figures['self_training']).self_training)
    assert figures['self_training'].endswith(os.path.join(
        'self_training', 'mc_nerf_cpu.py'))  # the default, the CPU section
    assert figures['batch_frames'] == spec.nerf_train.batch_frames
    assert 1 <= figures['threads'] <= os.cpu_count()
    # a step's rays: each of its frames' pools, own and auxiliary frames'
    # labelled and background rays, at most
    per_frame = (spec.rays.labelled + spec.rays.background) * (
        1 + len(spec.rays.aux_offsets))
    assert 0 < figures['train_rays_per_step'] <= (
        figures['batch_frames'] * per_frame)
    assert figures['labelled_rays_per_frame'] > 0
    for key in ('train_rays_per_second', 'render_rays_per_second',
                'mlp_gflop_per_second', 'bare_gflop_per_second'):
        assert 0 < figures[key] < math.inf, key
    # efficiency = bare stack time / step time = the two FLOP rates' ratio
    mlp, bare = (figures['mlp_gflop_per_second'],
                 figures['bare_gflop_per_second'])
    assert figures['efficiency'] == pytest.approx(
        mlp / bare, abs=_rounded_ratio(mlp, bare, 2) + 5e-4)


def test_busy_benchmark_times_the_fields_training(repo_root):
    """``busy --stage nerf``: a round's MC-NeRF steps quiet, beside a
    competing process and quiet again, with the round's governor."""
    figures = _figures(repo_root, 'busy', '--stage', 'nerf', '--frames',
                       '20', '--iters', '1', '--warmup', '1')
    assert figures['stage'] == 'nerf' and figures['thread_governor']
    assert 'self_training' in figures and 'config' not in figures
    assert (figures['frames'], figures['iters'], figures['competitors']) == (
        20, 1, 1)
    assert 1 <= figures['max_threads'] <= os.cpu_count()
    for phase in ('quiet', 'busy', 'quiet_after'):
        assert figures[f'{phase}_seconds_per_iter'] > 0
        assert figures[f'{phase}_cpu_seconds_per_iter'] > 0
        assert 1 <= figures[f'{phase}_threads'] <= figures['max_threads']
    busy, quiet = (figures['busy_seconds_per_iter'],
                   figures['quiet_seconds_per_iter'])
    assert figures['ratio'] == pytest.approx(
        busy / quiet, abs=_rounded_ratio(busy, quiet, 4) + 0.005)


class _Field(torch.nn.Module):
    """What :func:`train_nerf` needs of a field besides its steps."""

    device = torch.device('cpu')

    def __init__(self):
        super().__init__()
        self.weight = torch.nn.Parameter(torch.zeros(1))


@pytest.mark.parametrize('frames, batch_frames, iters', [
    (20, 8, 1), (20, 8, 5), (3, 8, 4),
    (56, 8, 29)])  # 29 / 7 epochs of 7 steps: 29, not ceil(29.000000000000004)
def test_busy_nerf_steps_are_the_iterations_asked_for(
        benchmarks, fake_clock, monkeypatch, frames, batch_frames, iters):
    """``NerfSteps.time(iters)`` runs the real :func:`train_nerf` (its
    steps faked, 0.25 s each on the fake clock, the governor's step
    0.005 s): ``iters`` steps of ``batch_frames`` frames, each after a
    governor step, and the seconds per iteration are theirs."""
    clock = fake_clock
    steps, governed = [], []

    def step(nerf, optimizer, rays, conditions):
        clock.now += 0.25
        steps.append(len(conditions))
        optimizer.step()
        return 1.0

    class Governor:
        def step(self):
            clock.now += 0.005
            governed.append(len(steps))

    monkeypatch.setattr(nerf_training, 'training_step', step)
    tokens = [f's/{i:03d}' for i in range(frames)]
    loop = object.__new__(benchmarks.mc_nerf.NerfSteps)  # no scene, no field
    loop.nerf, loop.governor = _Field(), Governor()
    loop.settings = NeRFTrainSettings(batch_frames=batch_frames)
    loop.pools = {t: LabelledRays(np.zeros((1, 3)), [[1.0, 0.0, 0.0]], [0],
                                  [1], [0], [[0, 0]], [0], [t])
                  for t in tokens}
    loop.conditions = {t: MapPrediction(t, MapElements(
        [0], np.zeros((1, 20, 3)), [0.9]), np.zeros((1, 4), np.float32))
        for t in tokens}
    figures = loop.time(iters)
    assert len(steps) == iters
    assert governed == list(range(iters))  # one before each step
    assert set(steps) == {min(batch_frames, frames)}
    assert figures['seconds_per_iter'] == pytest.approx(0.255, abs=1e-4)
    assert figures['threads'] == torch.get_num_threads()
    assert figures['cpu_seconds_per_iter'] >= 0
