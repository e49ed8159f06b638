"""eval: Chamfer-AP evaluation (BEV and 3D) of ``--frames`` generated frames,
each with about 30 GT elements (smooth curves and crossing rings, 20 to 60
raw vertices) and 50 predictions of 20 points (noisy, partial and duplicate
detections of the GT plus false positives). The data is generated before
the clock starts; the time is the evaluation alone (resampling, pruning,
distances, buffers, assignment, AP).
"""
import time

import numpy as np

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
    z = (rng.uniform(-1, 1, size=(n, 1))
         + rng.uniform(-0.05, 0.05, (n, 1)) * x)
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
