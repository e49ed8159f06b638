"""Draws a frame as one PNG: the camera images with their 2D labels
overlaid and a BEV plot of the GT map (and of predictions, if given).

    python tools/visualize.py DATA_ROOT [--split train] [--index I | --token T]
                              [--pred PREDS.json] [--out frame.png]
"""
import argparse
import os.path as osp
import sys

from projects.maprf.datasets import BaseMapDataset
from projects.maprf.structures import load_map_json
from projects.maprf.visualization import draw_frame


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description='Draw a frame.')
    parser.add_argument('data_root', help='a MapRF data root')
    parser.add_argument('--split', default='train')
    which = parser.add_mutually_exclusive_group()
    which.add_argument('--index', type=int, default=0, help='frame index')
    which.add_argument('--token', help='frame token, <scene>/<frame>')
    parser.add_argument('--pred', help='predictions (map JSON) to draw')
    parser.add_argument('--out', default='frame.png', help='PNG to write')
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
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
    except (FileNotFoundError, ValueError, KeyError, IndexError) as e:
        sys.exit(f'error: {e}')
    draw_frame(sample, gt, args.out, pred)
    print(f'written: {args.out} ({sample["token"]})')


if __name__ == '__main__':
    main()
