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

from projects.maprf.analysis import (LIFT_FIELDS, by_scene, diagnose,
                                     lift_scenes, ray_figures)
from projects.maprf.datasets import BaseMapDataset
from projects.maprf.evaluation import load_gt
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.structures import MAP_CLASSES
from projects.maprf.utils import atomic_write, dump_json_atomic

SETS = ('ipm', 'true')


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
        for i, field in enumerate(LIFT_FIELDS[name]):
            arrays[f'{name}_{field}'] = np.concatenate(
                [frames[t][i] for t in tokens])
    with atomic_write(path, 'wb') as f:
        np.savez(f, **arrays)


def load_cache(path, key):
    """The cached lifted points, or None where the cache is of other
    settings or made by an older version of this tool."""
    with np.load(path, allow_pickle=False) as data:
        names = {f'{n}_{f}' for n, fields in LIFT_FIELDS.items()
                 for f in fields + ('tokens', 'counts')}
        if str(data['key']) != key or not names <= set(data.files):
            return None
        lifted = {}
        for name, fields in LIFT_FIELDS.items():
            ends = np.cumsum(data[f'{name}_counts'])[:-1]
            parts = [np.split(data[f'{name}_{f}'], ends) for f in fields]
            lifted[name] = {t: tuple(p[i] for p in parts) for i, t in
                            enumerate(data[f'{name}_tokens'].tolist())}
    return lifted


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


def main(argv=None):
    args = parse_args(argv)
    cfg = dict(type='IPMLabeler', mode=args.mode,
               ground_height=args.ground_height)
    cfg.update(args.options)
    try:
        labeler = LABEL_GENERATORS.build(cfg)
        dataset = BaseMapDataset(args.data,
                                 osp.join('infos', f'{args.split}.json'),
                                 load_images=False)
        gt = load_gt(osp.join(args.data, 'gt', f'{args.split}.json')).samples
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
            lifted = lift_scenes(dataset, labeler, args.split, args.scenes,
                                 args.log, not args.quiet)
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
