"""Where IPM labels lose quality, stage by stage, against the bound of the
same pixels cast onto the true ground. An analysis: it reads the GT and
the world's true surface, so it evaluates a labeler and is never one.

    python tools/label_diagnosis.py --data DIR [--log LOG ...] [--split train]
        [--mode elevation] [--ground-height G] [--options KEY=VALUE ...]
        [--fit-options KEY=VALUE ...] [--scenes N]
        [--per-scene [--held-out SCENE ...]] [--cache FILE.npz]
        [--out FILE.json]

For two point sets per frame, ``ipm`` (the labeler's lifted pixels,
``IPMLabeler.frame_points``) and ``true`` (every labelled pixel's ray on the
true surface: the synthetic world rebuilt from its seed, or for an
Argoverse 2 replay the log's ground height; ``--log`` names the replay's
log folders), per class:

- ``lift``: per 2D instance, the median distance of its points inside the
  range to the frame's GT of its class (3D and BEV), summarised over
  instances (median, 90th percentile, share within 0.5 m);
- ``rays`` (``ipm`` only): per ray that meets both surfaces within the
  range, its lifted point against its true-surface point: the height
  error (median and 90th percentile of its size), the 90th percentile left
  after one offset per frame and instance (what one elevation per instance
  could not remove), the share more than 1 m off in BEV, and the mean
  signed height error (lifted minus true) in four lateral bands of the
  true point (ego frame: more than 4 m to the right, 0-4 m to the right,
  0-4 m and more than 4 m to the left), which shows a ground model that
  is too high or too low on one side of the drive;
- ``grouping``: instances with points in the range, the elements the
  fitting makes of them, and the GT's elements;
- ``fit``: the label AP after fitting (``fit_instances``, with
  ``--fit-options``), 3D and BEV.

``--per-scene`` adds the figures of every scene alone (for a replay of
several logs, one per log) and a table of them beside the pooled ones:
per scene and class the lift error, grouping and AP of both sets.
``--held-out`` names the scenes no setting was chosen on (for a replay,
``av2-<log id>``): their frames are pooled once more, apart, so that a
figure tuned on some logs is reported on the others.

``--cache`` keeps the lifted points (a NumPy file, no pickles) so that
fitting options can be compared in seconds; it is reused only when it was
made with the same data, split, scenes and labeler settings. Prints a
table and writes everything as JSON with ``--out``.
"""
import argparse
import json
import os.path as osp
import sys
import time
import zipfile

import numpy as np
from mmengine.config import DictAction
from tqdm import tqdm

from projects.maprf.analysis import (band_means, instance_lift_errors,
                                     offset_residuals, ray_lift_errors,
                                     scene_true_surface, true_points)
from projects.maprf.datasets import BaseMapDataset, dataset_scenes
from projects.maprf.evaluation import chamfer_ap
from projects.maprf.label_generators import fit_instances
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.structures import (MAP_CLASSES, MapElements, MapJSONSample,
                                       load_map_json)
from projects.maprf.utils import atomic_write, dump_json_atomic, read_json

SETS = ('ipm', 'true')
#: the cached arrays of each set, per frame
_FIELDS = dict(ipm=('points', 'classes', 'instances'),
               true=('points', 'classes', 'instances'),
               rays=('classes', 'instances', 'height', 'sideways',
                     'lateral'))
#: the lateral bands of the rays' mean height error, ego y, metres
BANDS = (-np.inf, -4.0, 0.0, 4.0, np.inf)


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--data', required=True, help='a synthetic or '
                        'Argoverse 2 replay data root')
    parser.add_argument('--log', nargs='+', default=[],
                        help='the Argoverse 2 log folders of a replay')
    parser.add_argument('--split', default='train')
    parser.add_argument('--mode', choices=('flat', 'elevation'),
                        default='elevation')
    parser.add_argument('--ground-height', type=float, default=None)
    parser.add_argument('--options', nargs='+', action=DictAction,
                        default={}, help='other IPMLabeler arguments')
    parser.add_argument('--fit-options', nargs='+', action=DictAction,
                        default={}, help='fit_instances arguments')
    parser.add_argument('--scenes', type=int, default=None,
                        help='only the first N scenes')
    parser.add_argument('--per-scene', action='store_true',
                        help='also the figures of every scene alone')
    parser.add_argument('--held-out', nargs='+', default=[],
                        help='with --per-scene: scenes also pooled apart '
                        '(those no setting was chosen on)')
    parser.add_argument('--cache', help='lifted points, made or reused')
    parser.add_argument('--out', help='write the figures here (JSON)')
    parser.add_argument('--quiet', action='store_true')
    return parser.parse_args(argv)


def lift(args, meta, dataset, labeler):
    """Per set, frame token -> (points, classes, instances); for ``rays``,
    frame token -> (classes, instances, height, sideways, lateral) of the
    rays that meet both surfaces within the range (``lateral``: the true
    point's ego y)."""
    out = {name: {} for name in _FIELDS}
    scenes = list(dataset_scenes(dataset))[:args.scenes]
    frames = sum(len(s) for s in scenes)
    bar = tqdm(total=frames, desc='lift', unit='frame', disable=args.quiet)
    for scene in scenes:
        ground = labeler.scene_ground_height(scene.data_meta)
        surface = (labeler.scene_surface(scene.poses, ground)
                   if labeler.uses_surface else None)
        truth = scene_true_surface(meta, args.split, scene.name, args.log)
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


def _cache_key(args, labeler):
    return json.dumps(dict(data=osp.abspath(args.data), split=args.split,
                           scenes=args.scenes, labeler=labeler.settings()),
                      sort_keys=True)


def save_cache(path, key, lifted):
    arrays = dict(key=np.array(key))
    for name, frames in lifted.items():
        tokens = list(frames)
        arrays[f'{name}_tokens'] = np.array(tokens, dtype=str)
        arrays[f'{name}_counts'] = np.array(
            [len(frames[t][0]) for t in tokens], np.int64)
        for i, field in enumerate(_FIELDS[name]):
            arrays[f'{name}_{field}'] = np.concatenate(
                [frames[t][i] for t in tokens])
    with atomic_write(path, 'wb') as f:
        np.savez(f, **arrays)


def load_cache(path, key):
    """The cached lifted points, or None where the cache is of other
    settings or made by an older version of this tool."""
    with np.load(path, allow_pickle=False) as data:
        names = {f'{n}_{f}' for n, fields in _FIELDS.items()
                 for f in fields + ('tokens', 'counts')}
        if str(data['key']) != key or not names <= set(data.files):
            return None
        lifted = {}
        for name, fields in _FIELDS.items():
            ends = np.cumsum(data[f'{name}_counts'])[:-1]
            parts = [np.split(data[f'{name}_{f}'], ends) for f in fields]
            lifted[name] = {t: tuple(p[i] for p in parts) for i, t in
                            enumerate(data[f'{name}_tokens'].tolist())}
    return lifted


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


def table(figures) -> str:
    rows = ['| set | class | lift 3D median / p90 (m) | BEV median | '
            'within 0.5 m | instances | elements | GT elements | '
            'AP 3D | AP BEV |', '|---' * 10 + '|']
    for name in SETS:
        f = figures[name]
        for c in MAP_CLASSES:
            lift3, lift2 = f['lift']['3d'][c], f['lift']['bev'][c]
            g = f['grouping'][c]
            rows.append(
                f'| {name} | {c} | {lift3.get("median", "-")} / '
                f'{lift3.get("p90", "-")} | {lift2.get("median", "-")} | '
                f'{lift3.get("within_0_5", "-")} | {g["instances"]} | '
                f'{g["elements"]} | {g["gt"]} | {f["fit"]["3d"]["AP"][c]} | '
                f'{f["fit"]["bev"]["AP"][c]} |')
        fit = f['fit']
        rows.append(f'| {name} | mAP | | | | | | | '
                    f'**{fit["3d"]["mAP"]}** | {fit["bev"]["mAP"]} |')
    rows += ['', '| ipm rays | rays | height error median / p90 (m) | '
             'p90 after one offset per instance | BEV > 1 m | mean height '
             'error (m), right > 4 / 0-4, left 0-4 / > 4 m |',
             '|---' * 6 + '|']
    for c, r in figures['rays'].items():
        bands = ' / '.join('-' if v is None else f'{v:+.3f}'
                           for v in r.get('height_mean_by_band', ()))
        rows.append(f'| {c} | {r["rays"]} | {r.get("height_median", "-")} / '
                    f'{r.get("height_p90", "-")} | '
                    f'{r.get("height_p90_per_instance_offset", "-")} | '
                    f'{r.get("bev_over_1m", "-")} | {bands or "-"} |')
    return '\n'.join(rows)


def scene_table(figures) -> str:
    """Per scene and pooled: each class's lift error (3D median), grouping
    (IPM instances, elements, GT) and AP 3D of both sets."""
    rows = ['| scene | class | lift 3D median ipm / true (m) | instances | '
            'elements | GT elements | AP 3D ipm | AP 3D true |',
            '|---' * 8 + '|']
    parts = dict(figures['scenes'], pooled={n: figures[n] for n in SETS})
    if 'held_out' in figures:
        parts['pooled, held out'] = figures['held_out']
    for scene, f in parts.items():
        for c in MAP_CLASSES:
            g = f['ipm']['grouping'][c]
            rows.append(
                f'| {scene} | {c} | '
                f'{f["ipm"]["lift"]["3d"][c].get("median", "-")} / '
                f'{f["true"]["lift"]["3d"][c].get("median", "-")} | '
                f'{g["instances"]} | {g["elements"]} | {g["gt"]} | '
                f'{f["ipm"]["fit"]["3d"]["AP"][c]} | '
                f'{f["true"]["fit"]["3d"]["AP"][c]} |')
        rows.append(f'| {scene} | mAP | | | | | '
                    f'**{f["ipm"]["fit"]["3d"]["mAP"]}** | '
                    f'{f["true"]["fit"]["3d"]["mAP"]} |')
    return '\n'.join(rows)


def by_scene(frames):
    """Frame token -> value, split by scene (tokens ``<scene>/<frame>``)."""
    out = {}
    for token, value in frames.items():
        out.setdefault(token.rsplit('/', 1)[0], {})[token] = value
    return out


def main(argv=None):
    args = parse_args(argv)
    cfg = dict(type='IPMLabeler', mode=args.mode,
               ground_height=args.ground_height)
    cfg.update(args.options)
    try:
        labeler = LABEL_GENERATORS.build(cfg)
        meta = read_json(osp.join(args.data, 'meta.json'),
                         'data root description')
        dataset = BaseMapDataset(args.data,
                                 osp.join('infos', f'{args.split}.json'),
                                 load_images=False)
        gt = load_map_json(osp.join(args.data, 'gt',
                                    f'{args.split}.json')).samples
    except (TypeError, ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    names = {info['token'].rsplit('/', 1)[0] for info in dataset.data_list}
    unknown = sorted(set(args.held_out) - names)
    if unknown:
        sys.exit(f'error: --held-out {unknown}: no such scene in '
                 f'{args.data}, split {args.split} (it has {sorted(names)})')
    key = _cache_key(args, labeler)
    lifted = None
    if args.cache and osp.isfile(args.cache):
        try:
            lifted = load_cache(args.cache, key)
        except (OSError, ValueError, KeyError, zipfile.BadZipFile) as e:
            sys.exit(f'error: {args.cache}: not a diagnosis cache ({e}); '
                     'delete it or name another')
    start = time.perf_counter()
    if lifted is not None:
        print(f'lifted points from {args.cache}', file=sys.stderr)
    else:
        try:
            lifted = lift(args, meta, dataset, labeler)
        except ValueError as e:
            sys.exit(f'error: {e}')
        if args.cache:
            save_cache(args.cache, key, lifted)
    seconds = time.perf_counter() - start
    figures = dict(data=args.data, split=args.split, labeler=cfg,
                   fit_options=args.fit_options,
                   frames=len(lifted['ipm']), lift_seconds=round(seconds, 1))
    for name in SETS:
        try:
            figures[name] = diagnose(lifted[name], gt, labeler.pc_range,
                                     args.fit_options)
        except TypeError as e:
            sys.exit(f'error: --fit-options: {e}')
        except KeyError as e:
            sys.exit(f'error: frame {e} has no GT in {args.data}/gt')
    figures['rays'] = ray_figures(lifted['rays'])
    print(table(figures))
    if args.per_scene:
        figures['scenes'] = {}
        for name in SETS:
            scenes = by_scene(lifted[name])
            for scene, frames in scenes.items():
                figures['scenes'].setdefault(scene, {})[name] = diagnose(
                    frames, gt, labeler.pc_range, args.fit_options)
            if args.held_out:
                figures.setdefault('held_out', {})[name] = diagnose(
                    {t: v for s in args.held_out
                     for t, v in scenes[s].items()}, gt, labeler.pc_range,
                    args.fit_options)
        print()
        print(scene_table(figures))
    if args.out:
        dump_json_atomic(figures, args.out, indent=1)


if __name__ == '__main__':
    main()
