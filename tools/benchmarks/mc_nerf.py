"""nerf: the MC-NeRF of ``--self-training`` (default the CPU section) on one
generated hilly scene of ``--frames`` frames: training steps of
``batch_frames`` frames on their pooled rays (labelled and background,
their own and the +-2 s frames'), forward, backward and AdamW, in rays per
second; rendering every labelled ray of the frames without gradients, in
rays per second. Conditions: the scene's GT elements with random instance
features (speed does not depend on where the elements come from).
``efficiency``: the FLOP/s of the field's MLP layers within a training
step, over the FLOP/s of a bare stack of the same layer shapes (the same
rows, forward and backward) timed in the same run; 1 would mean no
overhead at all for sampling, neighbour search, gathering and rendering.
"""
import dataclasses
import math
import os
import time

import numpy as np
import torch


def _bare_stack_seconds(shapes, iters, backward=True):
    """Seconds per pass of plain linear layers of these (rows, in, out)
    shapes, each on its own random input, ReLU after each."""
    layers = [(torch.randn(rows, fan_in, requires_grad=backward),
               torch.nn.Linear(fan_in, fan_out)) for rows, fan_in, fan_out
              in shapes]

    def step():
        total = sum(torch.relu(layer(x)).sum() for x, layer in layers)
        if backward:
            total.backward()

    step()
    start = time.perf_counter()
    for _ in range(iters):
        step()
    return (time.perf_counter() - start) / iters


def _nerf_scene(args, root):
    """The MC-NeRF of ``args.self_training`` (seeded) and one generated
    hilly scene of ``args.frames`` frames in ``root``: its frames (with 2D
    labels), their training rays (labelled and background, their own and
    the auxiliary frames') and conditions (the GT elements with random
    instance features: speed does not depend on where elements come
    from).

    Returns:
        tuple: ``spec`` (the :class:`SelfTrainingSettings`), ``nerf``,
        ``frames`` (samples), ``pools`` (token -> LabelledRays) and
        ``conditions`` (MapPrediction per frame, in frame order).
    """
    from mmengine.config import Config

    from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                           create_synthetic)
    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.evaluation import load_gt
    from projects.maprf.registry import MODELS
    from projects.maprf.self_training import SelfTrainingSettings
    from projects.maprf.self_training.stages import make_ray_pools
    from projects.maprf.structures import MapPrediction
    spec = SelfTrainingSettings.from_config(
        Config.fromfile(args.self_training).self_training)
    torch.manual_seed(args.seed)
    nerf = MODELS.build(dict(spec.nerf, instance_dims=64))
    rng = np.random.default_rng(args.seed)
    create_synthetic(root, WorldSettings(frames=args.frames),
                     dict(train=1), seed=args.seed, progress=False)
    dataset = BaseMapDataset(root, 'infos/train.json', load_images=False)
    pools = dict(make_ray_pools(dataset, spec.rays, progress=False))
    frames = [dataset[i] for i in range(len(dataset))]
    gt = load_gt(f'{root}/gt/train.json')
    conditions = [MapPrediction(
        f['token'], gt.samples[f['token']].to_elements(20),
        rng.normal(size=(len(gt.samples[f['token']]), 64)).astype(
            np.float32)) for f in frames]
    return spec, nerf, frames, pools, conditions


class NerfSteps:
    """A round's MC-NeRF training (:func:`train_nerf`: ``batch_frames``
    frames a step, each with its whole ray pool, AdamW) on the scene of
    :func:`_nerf_scene`, a :class:`ThreadGovernor` stepped before each
    step as in a round (none with ``--no-governor``)."""

    def __init__(self, args, root):
        from projects.maprf.utils import ThreadGovernor
        spec, self.nerf, frames, self.pools, conditions = _nerf_scene(
            args, root)
        self.conditions = {f['token']: c for f, c in zip(frames, conditions)}
        self.settings = spec.nerf_train
        self.governor = None if args.no_governor else ThreadGovernor()

    def time(self, iters):
        """Runs ``iters`` training steps.

        Returns:
            dict: ``seconds_per_iter`` (a step), ``cpu_seconds_per_iter``
            (all threads of this process) and ``threads`` (torch's thread
            count at the end).
        """
        from projects.maprf.self_training.stages import train_nerf
        per_epoch = math.ceil(len(self.pools) / self.settings.batch_frames)
        cpu = sum(os.times()[:2])
        start = time.perf_counter()
        train_nerf(self.nerf, self.pools, self.conditions,
                   dataclasses.replace(self.settings,
                                       epochs=iters / per_epoch),
                   progress=False, governor=self.governor)
        return dict(
            seconds_per_iter=round((time.perf_counter() - start) / iters, 4),
            cpu_seconds_per_iter=round((sum(os.times()[:2]) - cpu) / iters,
                                       4),
            threads=torch.get_num_threads())


def bench_nerf(args):
    import tempfile

    from mmengine.optim import OptimWrapper

    from projects.maprf.models.mc_nerf import sample_near_points
    from projects.maprf.self_training.stages import ray_batch, training_step
    from projects.maprf.structures import LabelledRays
    with tempfile.TemporaryDirectory() as root:
        spec, nerf, frames, pools, conditions = _nerf_scene(args, root)
    batch_frames = spec.nerf_train.batch_frames
    figures = dict(benchmark='nerf', self_training=args.self_training,
                   frames=args.frames, batch_frames=batch_frames,
                   threads=torch.get_num_threads())
    batches = [list(range(i, min(i + batch_frames, len(frames))))
               for i in range(0, len(frames), batch_frames)]
    optimizer = OptimWrapper(torch.optim.AdamW(nerf.parameters(), lr=1e-4))
    flops, bare, rays_trained, seconds = 0, 0.0, 0, 0.0
    for repeat in range(2):  # the first pass warms up
        for batch in batches:
            rays = ray_batch([pools[frames[i]['token']] for i in batch])
            batch_conditions = [conditions[i] for i in batch]
            start = time.perf_counter()
            training_step(nerf, optimizer, rays, batch_conditions)
            if repeat:
                seconds += time.perf_counter() - start
                rays_trained += len(rays['frames'])
                with torch.no_grad():
                    points = nerf.neural_points(batch_conditions)
                samples = sample_near_points(
                    rays['origins'], rays['directions'], rays['frames'],
                    points.positions, points.frames, points.num_frames,
                    nerf.near, nerf.far, nerf.step, nerf.radius,
                    nerf.num_neighbours, nerf.max_candidates)
                shapes = nerf.field.layer_shapes(
                    sum(len(conditions[i].elements) for i in batch),
                    len(points), int((samples.neighbours >= 0).sum()),
                    len(samples))
                # forward and backward: 3 x the forward's 2 x rows x in x out
                flops += 3 * sum(2 * rows * fan_in * fan_out
                                 for rows, fan_in, fan_out in shapes)
                bare += _bare_stack_seconds(shapes, 2)
    figures.update(
        train_rays_per_second=round(rays_trained / seconds, 1),
        train_rays_per_step=round(rays_trained / len(batches), 1),
        mlp_gflop_per_second=round(flops / seconds / 1e9, 2),
        bare_gflop_per_second=round(flops / bare / 1e9, 2),
        efficiency=round(bare / seconds, 3))
    labelled = [LabelledRays.from_sample(f) for f in frames]
    nerf.eval()
    start = time.perf_counter()
    for f, rays in zip(conditions, labelled):
        nerf.render_chunked(
            torch.as_tensor(rays.origins, dtype=torch.float32),
            torch.as_tensor(rays.directions, dtype=torch.float32),
            torch.zeros(len(rays), dtype=torch.long),
            nerf.neural_points([f]))
    seconds = time.perf_counter() - start
    figures.update(
        render_rays_per_second=round(sum(map(len, labelled)) / seconds, 1),
        labelled_rays_per_frame=round(sum(map(len, labelled)) / len(frames),
                                      1))
    return figures
