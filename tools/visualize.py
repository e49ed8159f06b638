"""Draws a frame as one PNG: the camera images with their 2D labels
overlaid and a BEV plot of the GT map (and of predictions, if given); or,
with ``--labels``, label sets against the GT in a BEV and a side view.

    python tools/visualize.py DATA_ROOT [--split train] [--index I | --token T]
                              [--pred PREDS.json] [--out frame.png]
    python tools/visualize.py DATA_ROOT --token T
                              --labels NAME=LABELS.json [...] --out cmp.png
"""
import argparse
import os.path as osp
import sys

from projects.maprf.datasets import BaseMapDataset
from projects.maprf.structures import load_map_json
from projects.maprf.visualization import draw_frame, draw_label_comparison


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Draw a frame.')
    parser.add_argument('data_root', help='a MapRF data root')
    parser.add_argument('--split', default='train')
    which = parser.add_mutually_exclusive_group()
    which.add_argument('--index', type=int, default=0, help='frame index')
    which.add_argument('--token', help='frame token, <scene>/<frame>')
    parser.add_argument('--pred', help='predictions (map JSON) to draw')
    parser.add_argument('--labels', nargs='+', metavar='NAME=FILE',
                        help='label sets (map JSON) to compare with the GT')
    parser.add_argument('--out', default='frame.png', help='PNG to write')
    return parser.parse_args(argv)


def _label_sets(specs, token):
    out = {}
    for spec in specs:
        name, sep, path = spec.partition('=')
        if not sep or not name or not path:
            raise ValueError(f'--labels takes NAME=FILE, got {spec!r}')
        sample = load_map_json(path).samples.get(token)
        if sample is None:
            raise ValueError(f'{path} has no labels for {token}')
        out[name] = sample
    return out


def main(argv=None):
    args = parse_args(argv)
    if args.labels and args.pred:
        sys.exit('error: --labels draws label sets against the GT; it does '
                 'not take --pred (pass the predictions as a label set)')
    try:
        dataset = BaseMapDataset(args.data_root,
                                 osp.join('infos', f'{args.split}.json'))
        index = (dataset.index_of(args.token)
                 if args.token else args.index)
        sample = dataset[index]
        gt_file = osp.join(args.data_root, 'gt', f'{args.split}.json')
        gt = (load_map_json(gt_file).samples.get(sample['token'])
              if osp.exists(gt_file) else None)
        pred = (load_map_json(args.pred).samples.get(sample['token'])
                if args.pred else None)
        label_sets = _label_sets(args.labels or (), sample['token'])
    except (FileNotFoundError, ValueError, KeyError, IndexError) as e:
        sys.exit(f'error: {e}')
    if label_sets:
        if gt is None:
            sys.exit(f'error: --labels needs the GT file {gt_file}')
        draw_label_comparison(gt, label_sets, args.out)
    else:
        draw_frame(sample, gt, args.out, pred)
    print(f'written: {args.out} ({sample["token"]})')


if __name__ == '__main__':
    main()
