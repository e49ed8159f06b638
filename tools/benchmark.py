"""Speed benchmarks; each prints one JSON line of figures.

    python tools/benchmark.py eval [--frames 6000] [--seed 0]
    python tools/benchmark.py render [--frames 100] [--seed 0]
    python tools/benchmark.py world [--frames 30] [--seed 0]
    python tools/benchmark.py ipm [--frames 40] [--seed 0]
    python tools/benchmark.py infer [--config CFG] [--checkpoint CKPT]
        [--frames 20] [--seed 0]

eval: Chamfer-AP evaluation (BEV and 3D) of ``--frames`` generated frames,
each with about 30 GT elements (smooth curves and crossing rings, 20 to 60
raw vertices) and 50 predictions of 20 points (noisy, partial and duplicate
detections of the GT plus false positives). The data is generated before
the clock starts; the time is the evaluation alone (resampling, pruning,
distances, buffers, assignment, AP).

render: the synthetic world's renderer at the default CPU resolution
(nuScenes-like rig, 6 cameras of 112 x 63, hilly terrain): ``--frames``
frames of one scene, timed for the rendering alone (ray casting and
shading) and for a frame's whole production (rendering, GT clipping, 2D
labels, JPEG and PNG encoding in memory). Scene building is reported
apart.

world: how far the hilly synthetic world's GT leaves the ego ground plane:
over ``--frames`` scenes (4 frames each, no rendering), the largest |z| of
the GT within the perception range per frame and its z span.

ipm: IPM weak labelling (IPMLabeler, flat and elevation modes) of one
generated hilly scene of ``--frames`` frames at the default resolution;
the generation is not timed; reading the 2D labels is timed apart and is
part of each mode's time.

infer: map-model inference (``--config``, default the tiny MapQR; weights
from ``--checkpoint`` if given: they do not change the time) on one
generated hilly scene of ``--frames`` frames at the default resolution:
the latency of one frame at a time and the time per frame in batches of
4, data loading excluded. Commands and figures: docs/benchmarks.md.
"""
import argparse
import json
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

    from projects.maprf.datasets.synthetic import (WorldSettings,
                                                   build_scene, load_rig)
    from projects.maprf.datasets.synthetic.generator import frame_elements
    from projects.maprf.datasets.synthetic.labels2d import project_labels
    from projects.maprf.datasets.synthetic.renderer import Renderer
    settings = WorldSettings(frames=max(args.frames, 20))
    start = time.perf_counter()
    world, poses, _ = build_scene(np.random.default_rng(args.seed),
                                  settings)
    rig = load_rig(settings.rig, settings.image_scale)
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
        pieces = frame_elements(world.elements, pose, settings.pc_range)
        semantic, instance = project_labels(pieces, rig, distances,
                                            settings.label_width)
        for image, sem, ins in zip(images, semantic, instance):
            cv2.imencode('.jpg', image, [cv2.IMWRITE_JPEG_QUALITY, 92])
            cv2.imencode('.png', sem)
            cv2.imencode('.png', ins.astype(np.uint16))
    full = time.perf_counter() - start
    w, h = rig.sizes[0]
    return dict(
        benchmark='render',
        cameras=len(rig),
        image=f'{w}x{h}',
        frames=args.frames,
        scene_build_seconds=round(build, 3),
        render_frames_per_second=round(args.frames / render, 1),
        frame_with_labels_frames_per_second=round(args.frames / full, 1),
        threads=torch.get_num_threads())


def bench_world(args):
    from projects.maprf.datasets.synthetic import WorldSettings, build_scene
    from projects.maprf.datasets.synthetic.generator import frame_elements
    settings = WorldSettings(terrain='hilly')
    departure, span, slope = [], [], []
    start = time.perf_counter()
    for i in range(args.frames):
        world, poses, _ = build_scene(
            np.random.default_rng([args.seed, 0, i]), settings)
        forward = poses[:, :3, 0]
        slope.append(np.abs(forward[:, 2] / np.linalg.norm(
            forward[:, :2], axis=1)).max())
        for f in range(0, len(poses), len(poses) // 4):
            pieces = frame_elements(world.elements, poses[f],
                                    settings.pc_range)
            if pieces:
                z = np.concatenate([p[2][:, 2] for p in pieces])
                departure.append(np.abs(z).max())
                span.append(np.ptp(z))
    departure, span = np.array(departure), np.array(span)
    return dict(
        benchmark='world',
        scenes=args.frames,
        frames=len(departure),
        departure_median_m=round(float(np.median(departure)), 3),
        departure_p90_m=round(float(np.percentile(departure, 90)), 3),
        departure_max_m=round(float(departure.max()), 3),
        z_span_over_1m_fraction=round(float((span > 1).mean()), 3),
        ego_slope_max=round(float(max(slope)), 3),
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


DEFAULT_CONFIG = os.path.normpath(os.path.join(
    os.path.dirname(os.path.abspath(__file__)), '..', 'configs', 'mapqr',
    'mapqr_tiny_synthetic_gt.py'))
BENCHMARKS = dict(eval=bench_eval, render=bench_render, world=bench_world,
                  ipm=bench_ipm, infer=bench_infer)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('benchmark', choices=sorted(BENCHMARKS))
    parser.add_argument('--frames', type=int, help='frames (scenes for '
                        'world); default: eval 6000, render 100, world 30, '
                        'ipm 40, infer 20')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--config', default=DEFAULT_CONFIG,
                        help='infer: the model config')
    parser.add_argument('--checkpoint', help='infer: weights to load '
                        '(default: none, the config\'s initialization)')
    args = parser.parse_args()
    if args.frames is None:
        args.frames = dict(eval=6000, render=100, world=30, ipm=40,
                           infer=20)[args.benchmark]
    figures = BENCHMARKS[args.benchmark](args)
    figures.update(
        cpu_count=os.cpu_count(), machine=platform.machine(),
        python=platform.python_version())
    print(json.dumps(figures))


if __name__ == '__main__':
    main()
