"""Makes a label set (map JSON, no scores) from a data root's 2D labels.

    python tools/make_labels.py ipm --data DIR --split train
        [--mode flat|elevation] [--surface trajectory|plane]
        [--ground-height H] [--options KEY=VALUE ...] --out LABELS.json

``ipm``: weak labels by inverse perspective mapping (IPMLabeler; paper,
Sec. III-A). Only the 2D labels, calibration and poses are read: the GT
files of the data root are not needed. ``--options`` sets any other
IPMLabeler argument (e.g. ``prior_weight=0.2 accumulate=True``). The file
is written atomically; ``meta`` records the generator's settings, the data
root and split and the data root's own provenance. Finished scenes are
kept in ``LABELS.json.partial/`` until the end, so an interrupted run
resumes where it stopped (with the same settings). Label quality:

    python tools/eval_map.py LABELS.json DIR/gt/train.json --dims 3
"""
import argparse
import json
import os
import os.path as osp
import re
import shutil
import sys
import time

from mmengine.config import DictAction

from projects.maprf.datasets import BaseMapDataset
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.structures import (MapJSONSample, dump_map_json,
                                       load_map_json)
from projects.maprf.utils import dump_json_atomic


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    sub = parser.add_subparsers(dest='generator', required=True)
    ipm = sub.add_parser('ipm', help='IPM weak labels (IPMLabeler)')
    ipm.add_argument('--data', required=True, help='a MapRF data root')
    ipm.add_argument('--split', default='train')
    ipm.add_argument('--mode', choices=['flat', 'elevation'],
                     default='elevation')
    ipm.add_argument('--surface', choices=['trajectory', 'plane'],
                     default='trajectory',
                     help="what an instance's elevation raises (elevation "
                     'mode): the drive\'s ground from the poses, or the '
                     'ground plane')
    ipm.add_argument('--ground-height', type=float, default=0.0,
                     help="the ground's z in the ego frame, metres (about "
                     '-0.33 for Argoverse 2)')
    ipm.add_argument('--options', nargs='+', action=DictAction, default={},
                     help='other IPMLabeler arguments, KEY=VALUE')
    ipm.add_argument('--out', required=True, help='the label set to write')
    ipm.add_argument('--quiet', action='store_true', help='no progress bar')
    return parser.parse_args(argv)


def _source_meta(root):
    path = osp.join(root, 'meta.json')
    if not osp.isfile(path):
        return None
    with open(path, encoding='utf-8') as f:
        meta = json.load(f)
    return {k: meta[k] for k in ('generator', 'source', 'seed', 'scenes',
                                 'logs') if k in meta}


def _open_partial(path, run):
    """The scenes an earlier run with the same settings finished
    (scene -> {token: MapJSONSample}), kept under ``path``."""
    settings_file = osp.join(path, 'run.json')
    if not osp.isdir(path):
        os.makedirs(path)
        dump_json_atomic(run, settings_file)
        return {}
    with open(settings_file, encoding='utf-8') as f:
        earlier = json.load(f)
    if earlier != run:
        raise ValueError(f'{path} holds an unfinished run with other '
                         f'settings ({earlier}); delete it to start over')
    done = {}
    for name in sorted(os.listdir(path)):
        if name.endswith('.scene.json'):
            scene = load_map_json(osp.join(path, name))
            done[scene.meta['scene']] = scene.samples
    return done


def main(argv=None):
    args = parse_args(argv)
    cfg = dict(type='IPMLabeler', mode=args.mode, surface=args.surface,
               ground_height=args.ground_height)
    cfg.update(args.options)
    try:
        labeler = LABEL_GENERATORS.build(cfg)
        dataset = BaseMapDataset(args.data,
                                 osp.join('infos', f'{args.split}.json'),
                                 load_images=False)
        source = _source_meta(args.data)
    except (TypeError, ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    partial = args.out + '.partial'
    run = dict(generator=labeler.settings(), data_root=osp.abspath(args.data),
               split=args.split)
    try:
        done = _open_partial(partial, run)
        resumed = sum(map(len, done.values()))
        start = time.perf_counter()
        if done:
            print(f'resuming: {len(done)} scenes done in {partial}')
        for scene, labels in labeler.label_scenes(
                dataset, skip=done, progress=not args.quiet):
            done[scene] = {t: MapJSONSample.from_elements(t, e)
                           for t, e in labels.items()}
            dump_map_json(
                osp.join(partial,
                         re.sub(r'[^\w.-]', '_', scene) + '.scene.json'),
                done[scene].values(), meta=dict(scene=scene),
                with_scores=False)
    except (ValueError, FileNotFoundError) as e:
        sys.exit(f'error: {e}')
    seconds = time.perf_counter() - start
    labels = {}
    for samples in done.values():
        labels.update(samples)
    meta = dict(label_set=args.generator, generator=labeler.settings(),
                data_root=osp.abspath(args.data), split=args.split,
                source=source, frames=len(labels),
                seconds=round(seconds, 1))
    dump_map_json(args.out,
                  (labels[info['token']] for info in dataset.data_list),
                  meta=meta, with_scores=False)
    shutil.rmtree(partial)
    count = sum(len(e.labels) for e in labels.values())
    fresh = len(labels) - resumed
    print(f'written: {args.out} ({len(labels)} frames, {count} elements; '
          f'{fresh} frames labelled in {seconds:.1f} s, '
          f'{seconds / max(fresh, 1):.3f} s per frame)')


if __name__ == '__main__':
    main()
