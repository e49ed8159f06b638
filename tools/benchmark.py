"""Speed benchmarks; each prints one JSON line of figures.

    python tools/benchmark.py eval [--frames 6000] [--seed 0]
    python tools/benchmark.py render [--frames 100] [--seed 0]
        [--label-scale 3]
    python tools/benchmark.py world [--frames 30] [--seed 0]
    python tools/benchmark.py ipm [--frames 40] [--seed 0]
    python tools/benchmark.py infer [--config CFG] [--checkpoint CKPT]
        [--frames 20] [--seed 0]
    python tools/benchmark.py train [--config CFG] [--frames 40]
        [--iters 20] [--warmup 5] [--seed 0]
    python tools/benchmark.py profile [--config CFG] [--frames 40]
        [--iters 10] [--warmup 3] [--seed 0]
    python tools/benchmark.py busy [--config CFG] [--competitors 1]
        [--frames 40] [--iters 20] [--warmup 5] [--seed 0]
        [--stage train|nerf] [--no-governor]

eval: Chamfer-AP evaluation (BEV and 3D) of ``--frames`` generated frames,
each with about 30 GT elements (smooth curves and crossing rings, 20 to 60
raw vertices) and 50 predictions of 20 points (noisy, partial and duplicate
detections of the GT plus false positives). The data is generated before
the clock starts; the time is the evaluation alone (resampling, pruning,
distances, buffers, assignment, AP).

render: the synthetic world's renderer at the default CPU resolution
(nuScenes-like rig, 6 cameras of 112 x 63, hilly terrain) with 2D labels
at ``--label-scale`` (default the world's, 3: 336 x 189) of every element
within the annotator's 60 m: ``--frames`` frames of one scene, timed for
the rendering alone (ray casting and shading) and for a frame's whole
production (rendering, GT clipping, 2D labels, JPEG and PNG encoding in
memory). Scene building is reported apart.

world: how far the hilly synthetic world's GT leaves the ego ground plane:
over ``--frames`` scenes (4 frames each, no rendering), the largest |z| of
the GT within the perception range per frame and its z span; the ego's
largest grade and roll; beside the ego (|x| < 5 m) the largest |z| of the
boundaries (``boundary_lift``: what the ego's own ground plane misses
there, crowns and cross slopes) and the height gap between the boundaries
on its left and right; the GT elements per frame per class and the share
of frames where a boundary ring is clipped into several pieces.

ipm: IPM weak labelling (IPMLabeler, flat and elevation modes) of one
generated hilly scene of ``--frames`` frames at the default resolution;
the generation is not timed; reading the 2D labels is timed apart and is
part of each mode's time.

infer: map-model inference (``--config``, default the tiny MapQR; weights
from ``--checkpoint`` if given: they do not change the time) on one
generated hilly scene of ``--frames`` frames at the default resolution:
the latency of one frame at a time and the time per frame in batches of
4, data loading excluded. Commands and figures: docs/benchmarks.md.

train: the training iterations of ``--config`` (default the tiny MapQR GT
run: its model, optimizer, batch size, pipeline and thread governor hook)
on one generated hilly scene of ``--frames`` frames (its GT as labels),
``--warmup`` untimed iterations, then ``--iters`` timed: seconds per
iteration, split into data (loading, JPEG decoding, pipeline, collation),
forward (with the losses and assignment), backward and optimizer, and the
CPU seconds of all the process's threads per iteration.

profile: the same iterations under torch's profiler: forward seconds per
iteration of each of the model's parts (its top-level modules, and the
children of the BEV encoder and of the head's decoder), the backward and
optimizer seconds, and the operators taking the most self CPU time
(forward and backward together: seconds and calls per iteration). The
profiler's bookkeeping makes the iterations slower than ``train``'s; read
the shares, not the totals.

busy: the same iterations quiet, then beside ``--competitors`` CPU-bound
processes that it starts (``python -c 'while True: pass'``) and kills,
then quiet again: seconds per iteration of each phase, CPU seconds, torch's
thread count at the end of each, and the busy / quiet ratio. ``--stage
nerf`` times a self-training round's MC-NeRF training instead (the steps
of :func:`train_nerf` on the scene and conditions of ``nerf``, with a
thread governor as a round has); ``--no-governor`` leaves torch's threads
alone (the training hook or the round's governor left out).

nerf: the MC-NeRF of ``--self-training`` (default the CPU section) on one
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
import argparse
import dataclasses
import json
import math
import os
import platform
import time

import numpy as np
import torch

from projects.maprf.evaluation import chamfer_ap
from projects.maprf.structures import MapJSONSample, resample_polylines


def _smooth_curves(rng, n, vertices):
    """n smooth 3-D curves in the 60 x 30 m range, (n, vertices, 3)."""
    t = np.linspace(0, 1, vertices)[None, :]
    start = rng.uniform([-30, -15], [30, 15], size=(n, 2))
    heading = rng.uniform(0, 2 * np.pi, size=(n, 1))
    length = rng.uniform(8, 60, size=(n, 1))
    bend = rng.uniform(-0.6, 0.6, size=(n, 1))
    angle = heading + bend * t
    step = length / (vertices - 1)
    x = start[:, :1] + np.cumsum(np.cos(angle) * step, axis=1)
    y = start[:, 1:] + np.cumsum(np.sin(angle) * step, axis=1)
    z = rng.uniform(-1, 1, size=(n, 1)) + rng.uniform(-0.05, 0.05,
                                                       (n, 1)) * x
    return np.stack([x, y, z], axis=-1)


def _rings(rng, n):
    """n closed rectangles (crossings), (n, 5, 3)."""
    centre = rng.uniform([-25, -12], [25, 12], size=(n, 1, 2))
    half = rng.uniform([1.5, 3], [3, 8], size=(n, 1, 2))
    corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1], [-1, -1]])
    xy = centre + corners[None] * half
    z = np.broadcast_to(rng.uniform(-1, 1, size=(n, 1, 1)), (n, 5, 1))
    return np.concatenate([xy, z], axis=-1)


def make_eval_data(frames, seed):
    """Generated GT and predictions, by token."""
    rng = np.random.default_rng(seed)
    gts, preds = {}, {}
    for f in range(frames):
        token = f'bench/{f:05d}'
        vertices = int(rng.integers(20, 61))
        lines = _smooth_curves(rng, 26, vertices)
        rings = resample_polylines(_rings(rng, 4), vertices)
        gt_points = np.concatenate([lines, rings])
        gt_labels = np.concatenate(
            [rng.choice([0, 2], size=26),
             np.ones(4, dtype=np.int64)])
        gts[token] = MapJSONSample(token, gt_labels, list(gt_points))
        # 34 detections of GT elements (some duplicated, some partial),
        # 16 false positives.
        source = rng.choice(30, size=34)
        det = resample_polylines(gt_points[source], 20)
        partial = rng.random(34) < 0.2
        det[partial] = resample_polylines(det[partial][:, :12], 20)
        det += rng.normal(0, rng.uniform(0.05, 1.0, (34, 1, 1)), det.shape)
        false = resample_polylines(_smooth_curves(rng, 16, 20), 20)
        pred_points = np.concatenate([det, false])
        pred_labels = np.concatenate(
            [gt_labels[source], rng.integers(0, 3, size=16)])
        scores = rng.random(50)
        preds[token] = MapJSONSample(token, pred_labels, list(pred_points),
                                     scores)
    return preds, gts


def bench_eval(args):
    preds, gts = make_eval_data(args.frames, args.seed)
    figures = dict(
        benchmark='eval',
        frames=args.frames,
        preds_per_frame=50,
        gt_per_frame=30)
    for dims, space in ((2, 'bev'), (3, '3d')):
        start = time.perf_counter()
        result = chamfer_ap(preds, gts, dims=dims)
        seconds = time.perf_counter() - start
        figures[f'{space}_seconds'] = round(seconds, 3)
        figures[f'{space}_frames_per_second'] = round(args.frames / seconds,
                                                      1)
        figures[f'{space}_mAP'] = round(result.mAP, 4)
    return figures


def bench_render(args):
    import cv2

    from projects.maprf.datasets.converters import (frame_elements, load_rig,
                                                    nearby_elements,
                                                    project_labels, scale_rig)
    from projects.maprf.datasets.synthetic import WorldSettings, build_scene
    from projects.maprf.datasets.synthetic.renderer import Renderer
    settings = WorldSettings(frames=max(args.frames, 20))
    if args.label_scale is not None:
        settings.label_scale = args.label_scale
    start = time.perf_counter()
    world, poses, _ = build_scene(np.random.default_rng(args.seed),
                                  settings)
    rig = load_rig(settings.rig, settings.image_scale)
    label_rig = scale_rig(rig, settings.label_scale)
    renderer = Renderer(world, rig)
    build = time.perf_counter() - start
    renderer.render(poses[0], 0)  # warm-up
    start = time.perf_counter()
    for f in range(args.frames):
        renderer.render(poses[f % len(poses)], f)
    render = time.perf_counter() - start
    start = time.perf_counter()
    for f in range(args.frames):
        pose = poses[f % len(poses)]
        images, distances = renderer.render(pose, f)
        frame_elements(world.elements, pose, settings.pc_range)  # the GT
        semantic, instance = project_labels(
            nearby_elements(world.elements, pose,
                            settings.annotator_distance), label_rig,
            distances, settings.label_width,
            max_distance=settings.annotator_distance)
        for image, sem, ins in zip(images, semantic, instance):
            cv2.imencode('.jpg', image, [cv2.IMWRITE_JPEG_QUALITY, 92])
            cv2.imencode('.png', sem)
            cv2.imencode('.png', ins.astype(np.uint16))
    full = time.perf_counter() - start
    w, h = rig.sizes[0]
    label_w, label_h = label_rig.sizes[0]
    return dict(
        benchmark='render',
        cameras=len(rig),
        image=f'{w}x{h}',
        labels=f'{label_w}x{label_h}',
        frames=args.frames,
        scene_build_seconds=round(build, 3),
        render_frames_per_second=round(args.frames / render, 1),
        frame_with_labels_frames_per_second=round(args.frames / full, 1),
        threads=torch.get_num_threads())


def bench_world(args):
    from collections import Counter

    from projects.maprf.datasets.converters import frame_elements
    from projects.maprf.datasets.synthetic import WorldSettings, build_scene
    from projects.maprf.structures import MAP_CLASSES
    settings = WorldSettings(terrain='hilly')
    departure, span, slope, roll, lift, gap = [], [], [], [], [], []
    counts, split = [], []
    start = time.perf_counter()
    for i in range(args.frames):
        world, poses, _ = build_scene(
            np.random.default_rng([args.seed, 0, i]), settings)
        forward = poses[:, :3, 0]
        slope.append(np.abs(forward[:, 2] / np.linalg.norm(
            forward[:, :2], axis=1)).max())
        roll.append(np.abs(poses[:, 2, 1]).max())
        for f in range(0, len(poses), len(poses) // 4):
            pieces = frame_elements(world.elements, poses[f],
                                    settings.pc_range)
            counts.append(np.bincount([p[1] for p in pieces],
                                      minlength=len(MAP_CLASSES)))
            rings = Counter(p[0] for p in pieces if p[1] == 2)
            split.append(max(rings.values(), default=0) >= 2)
            if pieces:
                z = np.concatenate([p[2][:, 2] for p in pieces])
                departure.append(np.abs(z).max())
                span.append(np.ptp(z))
            edges = [p[2] for p in pieces if p[1] == 2]
            edges = np.concatenate(edges) if edges else np.zeros((0, 3))
            edges = edges[np.abs(edges[:, 0]) < 5]  # beside the ego
            if len(edges):
                lift.append(np.abs(edges[:, 2]).max())
            left, right = edges[edges[:, 1] > 0], edges[edges[:, 1] < 0]
            if len(left) and len(right):
                gap.append(abs(left[:, 2].mean() - right[:, 2].mean()))
    departure, span, lift = np.array(departure), np.array(span), np.array(
        lift)
    counts = np.mean(counts, axis=0)
    return dict(
        benchmark='world',
        scenes=args.frames,
        frames=len(departure),
        departure_median_m=round(float(np.median(departure)), 3),
        departure_p90_m=round(float(np.percentile(departure, 90)), 3),
        departure_max_m=round(float(departure.max()), 3),
        z_span_over_1m_fraction=round(float((span > 1).mean()), 3),
        ego_slope_max=round(float(max(slope)), 3),
        ego_roll_max=round(float(max(roll)), 3),
        boundary_lift_median_m=round(float(np.median(lift)), 3),
        boundary_lift_p90_m=round(float(np.percentile(lift, 90)), 3),
        side_gap_median_m=round(float(np.median(gap)), 3),
        side_gap_max_m=round(float(max(gap)), 3),
        elements_per_frame={c: round(float(n), 2)
                            for c, n in zip(MAP_CLASSES, counts)},
        ring_split_frame_fraction=round(float(np.mean(split)), 3),
        seconds=round(time.perf_counter() - start, 1))


def bench_ipm(args):
    import tempfile

    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.datasets.synthetic import (WorldSettings,
                                                   create_synthetic)
    from projects.maprf.label_generators import IPMLabeler
    figures = dict(benchmark='ipm', frames=args.frames)
    with tempfile.TemporaryDirectory() as root:
        create_synthetic(root, WorldSettings(frames=args.frames),
                         dict(train=1), seed=args.seed, progress=False)
        dataset = BaseMapDataset(root, 'infos/train.json',
                                 load_images=False)
        first = dataset[0]  # warm-up
        height, width = first['labels2d'][0]['semantic'].shape
        figures.update(image=f'{width}x{height}', cameras=len(first['cams']),
                       threads=torch.get_num_threads())
        start = time.perf_counter()
        for i in range(len(dataset)):
            dataset[i]
        figures['load_2d_labels_seconds_per_frame'] = round(
            (time.perf_counter() - start) / len(dataset), 4)
        for name, kwargs in (('flat', dict(mode='flat')),
                             ('elevation_plane', dict(surface='plane')),
                             ('elevation_trajectory',
                              dict(surface='trajectory'))):
            start = time.perf_counter()
            labels = IPMLabeler(**kwargs).label_dataset(dataset,
                                                        progress=False)
            seconds = time.perf_counter() - start
            figures[f'{name}_seconds_per_frame'] = round(
                seconds / len(dataset), 4)
            figures[f'{name}_elements_per_frame'] = round(
                sum(map(len, labels.values())) / len(dataset), 2)
    return figures


def bench_infer(args):
    import tempfile

    from mmengine.config import Config
    from mmengine.dataset import pseudo_collate
    from mmengine.registry import init_default_scope
    from mmengine.runner import load_checkpoint

    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.datasets.synthetic import (WorldSettings,
                                                   create_synthetic)
    from projects.maprf.registry import MODELS
    init_default_scope('maprf')
    cfg = Config.fromfile(args.config)
    model = MODELS.build(cfg.model)
    if args.checkpoint:
        load_checkpoint(model, args.checkpoint, map_location='cpu')
    params = sum(p.numel() for p in model.parameters())
    figures = dict(benchmark='infer', config=args.config,
                   checkpoint=args.checkpoint, frames=args.frames,
                   parameters=params, threads=torch.get_num_threads())
    with tempfile.TemporaryDirectory() as root:
        create_synthetic(root, WorldSettings(frames=args.frames),
                         dict(train=1), seed=args.seed, progress=False)
        dataset = BaseMapDataset(
            root, 'infos/train.json', load_labels2d=False,
            pipeline=cfg.train_dataloader.dataset.pipeline)
        frames = [dataset[i] for i in range(len(dataset))]
    inputs = frames[0]['inputs']
    figures.update(cameras=inputs.shape[0],
                   image=f'{inputs.shape[3]}x{inputs.shape[2]}')
    model.eval()
    with torch.no_grad():
        model.test_step(pseudo_collate(frames[:1]))  # warm-up
        start = time.perf_counter()
        for frame in frames:
            model.test_step(pseudo_collate([frame]))
        figures['latency_seconds_per_frame'] = round(
            (time.perf_counter() - start) / len(frames), 4)
        start = time.perf_counter()
        for i in range(0, len(frames), 4):
            model.test_step(pseudo_collate(frames[i:i + 4]))
        figures['batch4_seconds_per_frame'] = round(
            (time.perf_counter() - start) / len(frames), 4)
    return figures


class _TrainingLoop:
    """The config's training iterations (``BaseModel.train_step``'s steps)
    on one generated hilly scene of ``args.frames`` frames in ``root``,
    served with its GT as ``labels3d``: the config's model, optimizer and
    training loader (batch size, pipeline, workers), and its thread
    governor hook (``default_hooks.thread_governor``, if it has one) before
    each iteration, as in training."""

    def __init__(self, args, root):
        from mmengine.config import Config
        from mmengine.logging import MMLogger
        from mmengine.optim import build_optim_wrapper
        from mmengine.registry import init_default_scope
        from mmengine.runner import Runner

        from projects.maprf.datasets import BaseMapDataset
        from projects.maprf.datasets.synthetic import (WorldSettings,
                                                       create_synthetic)
        from projects.maprf.registry import HOOKS, MODELS
        init_default_scope('maprf')
        # the optimizer's parameter log would break the one JSON line
        MMLogger.get_instance('benchmark', log_level='WARNING')
        cfg = Config.fromfile(args.config)
        torch.manual_seed(args.seed)
        self.model = MODELS.build(cfg.model)
        self.model.init_weights()
        self.model.train()
        self.optim = build_optim_wrapper(self.model, cfg.optim_wrapper)
        hook = cfg.default_hooks.get('thread_governor')
        self.governor = HOOKS.build(hook).governor if (
            hook and not args.no_governor) else None
        create_synthetic(root, WorldSettings(frames=args.frames),
                         dict(train=1), seed=args.seed, progress=False)
        train = cfg.train_dataloader
        dataset = BaseMapDataset(
            root, 'infos/train.json', label_file=f'{root}/gt/train.json',
            supervised=True,
            load_labels2d=train.dataset.get('load_labels2d', True),
            pipeline=train.dataset.pipeline)
        self.loader = Runner.build_dataloader(
            dict(batch_size=train.batch_size, num_workers=train.num_workers,
                 sampler=dict(type='DefaultSampler', shuffle=True),
                 dataset=dataset), seed=args.seed)
        self.batches = self._batches()

    def _batches(self):
        while True:
            yield from self.loader

    def time(self, iters):
        """Runs ``iters`` iterations.

        Returns:
            dict: seconds per iteration and per part: ``data`` (loading,
            decoding, pipeline, collation), ``forward`` (preprocessing,
            forward, losses and assignment), ``backward``, ``optimizer``
            (gradient clipping, step, zeroing); ``cpu_seconds_per_iter``
            (all threads of this process) and ``threads`` (torch's thread
            count at the end).
        """
        model, optim = self.model, self.optim
        parts = dict(data=0.0, forward=0.0, backward=0.0, optimizer=0.0)
        clock = time.perf_counter
        cpu = sum(os.times()[:2])
        start = clock()
        for _ in range(iters):
            if self.governor is not None:
                self.governor.step()
            t0 = clock()
            data = next(self.batches)
            t1 = clock()
            with optim.optim_context(model):
                losses = model(**model.data_preprocessor(data, True),
                               mode='loss')
            loss = model.parse_losses(losses)[0]
            t2 = clock()
            optim.backward(loss)
            t3 = clock()
            optim.step()
            optim.zero_grad()
            t4 = clock()
            for name, seconds in zip(parts, (t1 - t0, t2 - t1, t3 - t2,
                                             t4 - t3)):
                parts[name] += seconds
        figures = dict(seconds_per_iter=round((clock() - start) / iters, 4))
        figures.update({f'{name}_seconds_per_iter': round(seconds / iters, 4)
                        for name, seconds in parts.items()})
        figures.update(cpu_seconds_per_iter=round(
            (sum(os.times()[:2]) - cpu) / iters, 4),
                       threads=torch.get_num_threads())
        return figures


def bench_train(args):
    import tempfile
    figures = dict(benchmark='train', config=args.config, frames=args.frames,
                   iters=args.iters, max_threads=torch.get_num_threads())
    with tempfile.TemporaryDirectory() as root:
        loop = _TrainingLoop(args, root)
        loop.time(args.warmup)
        figures.update(loop.time(args.iters))
    figures.update(batch_size=loop.loader.batch_size,
                   thread_governor=loop.governor is not None)
    return figures


def _part_timers(model):
    """Forward-time accumulators on a model's parts: its top-level
    modules and, summed over the layers of its BEV encoder and of its
    head's decoder, their attention and feed-forward blocks (name ->
    seconds, filled by hooks; a block counts in its parent too)."""
    clock, seconds, handles = time.perf_counter, {}, []
    parts = [(n, m) for n, m in model.named_children()
             if n != 'data_preprocessor']
    for prefix in ('bev_encoder', 'head.decoder'):
        try:
            layers = model.get_submodule(f'{prefix}.layers')
        except AttributeError:
            continue
        parts += [(f'{prefix}.{n}', m) for layer in layers
                  for n, m in layer.named_children()
                  if n in ('self_attn', 'cross_attn', 'ffn')]
    for name, module in parts:
        seconds[name] = 0.0

        def before(_, __, name=name):
            seconds[name] -= clock()

        def after(_, __, ___, name=name):
            seconds[name] += clock()
        handles += [module.register_forward_pre_hook(before),
                    module.register_forward_hook(after)]
    return seconds, handles


def bench_profile(args):
    import tempfile

    from torch.profiler import ProfilerActivity, profile
    figures = dict(benchmark='profile', config=args.config,
                   frames=args.frames, iters=args.iters,
                   threads=torch.get_num_threads())
    with tempfile.TemporaryDirectory() as root:
        loop = _TrainingLoop(args, root)
        loop.time(args.warmup)
        seconds, handles = _part_timers(loop.model)
        with profile(activities=[ProfilerActivity.CPU]) as prof:
            figures.update(loop.time(args.iters))
        for h in handles:
            h.remove()
    figures['forward_seconds_by_part'] = {
        k: round(v / args.iters, 4) for k, v in seconds.items()}
    ops = sorted(prof.key_averages(), key=lambda e: -e.self_cpu_time_total)
    figures['top_ops'] = [
        dict(op=e.key, self_seconds_per_iter=round(
            e.self_cpu_time_total / 1e6 / args.iters, 4),
             calls_per_iter=round(e.count / args.iters, 1))
        for e in ops[:15]]
    return figures


def bench_busy(args):
    import subprocess
    import sys
    import tempfile
    figures = dict(benchmark='busy', stage=args.stage, frames=args.frames,
                   iters=args.iters, competitors=args.competitors,
                   max_threads=torch.get_num_threads())
    if args.stage == 'nerf':
        figures.update(self_training=args.self_training)
    else:
        figures.update(config=args.config)
    with tempfile.TemporaryDirectory() as root:
        loop = (_NerfSteps if args.stage == 'nerf' else _TrainingLoop)(
            args, root)
        loop.time(args.warmup)
        phases = dict(quiet=loop.time(args.iters))
        competitors = [
            subprocess.Popen([sys.executable, '-c', 'while True: pass'])
            for _ in range(args.competitors)]
        try:
            time.sleep(1.0)
            phases['busy'] = loop.time(args.iters)
        finally:
            for process in competitors:
                process.kill()
                process.wait()
        phases['quiet_after'] = loop.time(args.iters)
    for phase, result in phases.items():
        figures.update({f'{phase}_{key}': result[key] for key in (
            'seconds_per_iter', 'cpu_seconds_per_iter', 'threads')})
    figures.update(
        ratio=round(phases['busy']['seconds_per_iter'] /
                    phases['quiet']['seconds_per_iter'], 2),
        thread_governor=loop.governor is not None)
    return figures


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

    from projects.maprf.datasets import BaseMapDataset
    from projects.maprf.datasets.synthetic import (WorldSettings,
                                                   create_synthetic)
    from projects.maprf.registry import MODELS
    from projects.maprf.self_training import SelfTrainingSettings
    from projects.maprf.self_training.stages import make_ray_pools
    from projects.maprf.structures import MapPrediction, load_map_json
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
    gt = load_map_json(f'{root}/gt/train.json')
    conditions = [MapPrediction(
        f['token'], gt.samples[f['token']].to_elements(20),
        rng.normal(size=(len(gt.samples[f['token']]), 64)).astype(
            np.float32)) for f in frames]
    return spec, nerf, frames, pools, conditions


class _NerfSteps:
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


DEFAULT_SELF_TRAINING = os.path.normpath(os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', 'configs', '_base_',
    'self_training', 'mc_nerf_cpu.py'))
DEFAULT_CONFIG = os.path.normpath(os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', 'configs', 'mapqr',
    'mapqr_tiny_synthetic_gt.py'))
BENCHMARKS = dict(eval=bench_eval, render=bench_render, world=bench_world,
                  ipm=bench_ipm, infer=bench_infer, train=bench_train,
                  profile=bench_profile, busy=bench_busy, nerf=bench_nerf)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('benchmark', choices=sorted(BENCHMARKS))
    parser.add_argument('--frames', type=int, help='frames (scenes for '
                        'world); default: eval 6000, render 100, world 30, '
                        'ipm 40, infer 20, train and busy 40')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--label-scale', type=float,
                        help="render: 2D label size relative to the images "
                        "(default the world's)")
    parser.add_argument('--config', default=DEFAULT_CONFIG,
                        help='infer, train, busy: the model config')
    parser.add_argument('--checkpoint', help='infer: weights to load '
                        '(default: none, the config\'s initialization)')
    parser.add_argument('--iters', type=int, default=20,
                        help='train, busy: timed iterations (per phase)')
    parser.add_argument('--warmup', type=int, default=5,
                        help='train, busy: untimed iterations first')
    parser.add_argument('--competitors', type=int, default=1,
                        help='busy: competing CPU-bound processes')
    parser.add_argument('--stage', choices=('train', 'nerf'),
                        default='train', help='busy: what is timed, the '
                        "map model's training iterations or a round's "
                        'MC-NeRF training steps')
    parser.add_argument('--no-governor', action='store_true',
                        help='busy: without the thread governor')
    parser.add_argument('--self-training', default=DEFAULT_SELF_TRAINING,
                        help='nerf: the config with the self_training '
                        'section')
    args = parser.parse_args()
    if args.frames is None:
        args.frames = dict(eval=6000, render=100, world=30, ipm=40,
                           infer=20, train=40, profile=40,
                           busy=20 if args.stage == 'nerf' else 40,
                           nerf=20)[args.benchmark]
    figures = BENCHMARKS[args.benchmark](args)
    figures.update(
        cpu_count=os.cpu_count(), machine=platform.machine(),
        python=platform.python_version())
    print(json.dumps(figures))


if __name__ == '__main__':
    main()
