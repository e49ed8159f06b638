"""The label diagnosis's stages (``tools/label_diagnosis.py``): every
labelled pixel lifted by the labeler and onto the true surface, then per
class the lift error, the grouping and the fitted labels' AP of each
point set, and the rays' height errors. It reads the GT and rebuilds the
true surface: an analysis, never a labeler."""
from typing import Optional, Sequence

import numpy as np
from tqdm import tqdm

from ..datasets import dataset_scenes
from ..evaluation import chamfer_ap
from ..label_generators import fit_instances
from ..structures import MAP_CLASSES, MapElements, MapJSONSample
from .label_diagnosis import (band_means, instance_lift_errors,
                              offset_residuals, ray_lift_errors)
from .true_surface import scene_true_surface, true_points

__all__ = ['BANDS', 'LIFT_FIELDS', 'by_scene', 'diagnose', 'lift_scenes',
           'ray_figures']

#: the arrays of each lifted set, per frame
LIFT_FIELDS = dict(ipm=('points', 'classes', 'instances'),
                   true=('points', 'classes', 'instances'),
                   rays=('classes', 'instances', 'height', 'sideways',
                         'lateral'))
#: the lateral bands of the rays' mean height error, ego y, metres
BANDS = (-np.inf, -4.0, 0.0, 4.0, np.inf)


def lift_scenes(dataset, labeler, split: str,
                scenes: Optional[int] = None,
                logs: Optional[Sequence[str]] = None,
                progress: bool = True) -> dict:
    """Every labelled pixel of a split lifted twice: by the labeler
    (``ipm``) and onto the true surface (``true``).

    Args:
        dataset (BaseMapDataset): the split (2D labels, poses, cameras).
        labeler (IPMLabeler): the labeler whose lifting is measured.
        split (str): the split's name (for the true surface).
        scenes (int, optional): the first this many scenes only.
        logs (Sequence[str], optional): an Argoverse 2 replay's log
            folders (its true ground).
        progress (bool): show a progress bar.

    Returns:
        dict: per set (``ipm``, ``true``), frame token -> (points (N, 3)
        ego frame metres, classes (N,), instances (N,)); for ``rays``,
        frame token -> (classes, instances, height, sideways, lateral) of
        the rays that meet both surfaces within the range (``lateral``:
        the true point's ego y, metres).
    """
    out = {name: {} for name in LIFT_FIELDS}
    chosen = list(dataset_scenes(dataset))[:scenes]
    frames = sum(len(s) for s in chosen)
    bar = tqdm(total=frames, desc='lift', unit='frame', disable=not progress)
    meta = dataset.data_meta
    for scene in chosen:
        ground = labeler.scene_ground_height(scene.data_meta)
        surface = (labeler.scene_surface(scene.poses, ground)
                   if labeler.uses_surface else None)
        truth = scene_true_surface(meta, split, scene.name, logs)
        for info in scene.infos:
            sample = scene.sample(info['token'])
            others = [scene.sample(t)
                      for t in labeler.neighbour_tokens(scene, info)]
            rays, lifted, lifted_hit = labeler.cast_rays(
                sample, others, surface, ground)
            points, hit = true_points(rays.origins, rays.directions,
                                      sample['ego2global'], truth,
                                      labeler.max_distance)
            token = info['token']
            for name, keep, at in (('ipm', lifted_hit, lifted),
                                   ('true', hit, points)):
                out[name][token] = (at[keep], rays.classes[keep],
                                    rays.instances[keep])
            rows, height, sideways = ray_lift_errors(
                lifted, points, lifted_hit & hit, labeler.pc_range)
            out['rays'][token] = (rays.classes[rows], rays.instances[rows],
                                  height, sideways, points[rows, 1])
            bar.update()
    bar.close()
    return out


def _summary(values):
    values = np.concatenate(values) if values else np.zeros(0)
    values = values[np.isfinite(values)]
    if not len(values):
        return dict(instances=0)
    return dict(instances=len(values),
                median=round(float(np.median(values)), 3),
                p90=round(float(np.percentile(values, 90)), 3),
                within_0_5=round(float(np.mean(values <= 0.5)), 3))


def diagnose(frames, gt, pc_range, fit_options):
    """The stages' figures of one point set (see the module's
    description)."""
    errors = {d: {c: [] for c in MAP_CLASSES} for d in (3, 2)}
    counts = {c: dict(instances=0, elements=0, gt=0) for c in MAP_CLASSES}
    labels = {}
    for token, (points, classes, instances) in frames.items():
        for dims in (3, 2):
            for name, e in instance_lift_errors(points, classes, instances,
                                                gt[token], pc_range,
                                                dims).items():
                errors[dims][name].append(e)
        elements = (fit_instances(points, instances, classes, pc_range,
                                  **fit_options) if len(points) else
                    MapElements.empty(20, 3))
        labels[token] = MapJSONSample.from_elements(token, elements)
        for cls, name in enumerate(MAP_CLASSES):
            counts[name]['instances'] += len(errors[3][name][-1])
            counts[name]['elements'] += int((elements.labels == cls).sum())
            counts[name]['gt'] += int((gt[token].labels == cls).sum())
    result = dict(lift={f'{space}': {c: _summary(errors[d][c])
                                     for c in MAP_CLASSES}
                        for d, space in ((3, '3d'), (2, 'bev'))},
                  grouping=counts, fit={})
    subset = {t: gt[t] for t in frames}
    for dims, space in ((3, '3d'), (2, 'bev')):
        ap = chamfer_ap(labels, subset, dims=dims)
        result['fit'][space] = dict(
            mAP=round(float(ap.mAP), 4),
            AP={c: round(float(ap.class_AP[c]), 4) for c in MAP_CLASSES})
    return result


def ray_figures(frames):
    """Per class, the rays' lift errors against the true surface (see the
    module's description)."""
    parts = list(frames.values())
    classes, instances, height, sideways, lateral = (
        np.concatenate([p[i] for p in parts]) if parts else np.zeros(0)
        for i in range(5))
    frame = np.repeat(np.arange(len(parts)), [len(p[0]) for p in parts])
    out = {}
    for cls, name in enumerate(MAP_CLASSES):
        rows = classes == cls
        if not rows.any():
            out[name] = dict(rays=0)
            continue
        size = np.abs(height[rows])
        left = np.abs(offset_residuals(
            height[rows], frame[rows] * (int(instances.max()) + 1) +
            instances[rows]))
        out[name] = dict(
            rays=int(rows.sum()),
            height_median=round(float(np.median(size)), 3),
            height_p90=round(float(np.percentile(size, 90)), 3),
            height_p90_per_instance_offset=round(
                float(np.percentile(left, 90)), 3),
            bev_over_1m=round(float(np.mean(sideways[rows] > 1.0)), 3),
            height_mean_by_band=[
                None if v is None else round(v, 3)
                for v in band_means(height[rows], lateral[rows], BANDS)])
    return out


def by_scene(frames):
    """Frame token -> value, split by scene (tokens ``<scene>/<frame>``)."""
    out = {}
    for token, value in frames.items():
        out.setdefault(token.rsplit('/', 1)[0], {})[token] = value
    return out
