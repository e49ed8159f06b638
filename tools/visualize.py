"""Draws a frame as one PNG: the camera images with their 2D labels
overlaid and a BEV plot of the GT map (and of predictions, if given); or,
with ``--labels``, label sets against the GT in a BEV and a side view.

    python tools/visualize.py DATA_ROOT [--split train] [--index I | --token T]
                              [--pred PREDS.json] [--out frame.png]
    python tools/visualize.py DATA_ROOT --token T
                              --labels NAME=LABELS.json [...] --out cmp.png
    python tools/visualize.py DATA_ROOT --token T
                              --nerf-round LABELS.json.round
                              [--camera NAME] --out rendered.png

``--nerf-round``: a camera's 2D labels beside the semantics and opacity
the round's trained MC-NeRF renders for it (conditioned on the frame's
kept predictions; ``tools/make_labels.py nerf`` makes the folder).
"""
import argparse
import os.path as osp
import sys

import torch

from projects.maprf.datasets import BaseMapDataset
from projects.maprf.evaluation import load_gt
from projects.maprf.self_training import load_round
from projects.maprf.structures import load_map_json
from projects.maprf.visualization import (draw_frame, draw_label_comparison,
                                          draw_rendered_semantics)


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
    parser.add_argument('--nerf-round', help="a self-training round's "
                        'folder: draw the MC-NeRF\'s rendering of a camera')
    parser.add_argument('--camera', help='--nerf-round: the camera (name; '
                        'default the first)')
    parser.add_argument('--out', default='frame.png', help='PNG to write')
    return parser.parse_args(argv)


def draw_round_rendering(sample, folder, camera, out_file):
    """A camera's 2D labels against the round's MC-NeRF rendering."""
    nerf, predictions, matches = load_round(folder)
    token = sample['token']
    if token not in matches:
        raise ValueError(f'{folder} has no matches for {token}')
    names = [cam['name'] for cam in sample['cams']]
    if camera and camera not in names:
        raise ValueError(f'{token} has no camera {camera!r} ({names})')
    index = names.index(camera) if camera else 0
    cam, labels = sample['cams'][index], sample['labels2d'][index]
    height, width = labels['semantic'].shape
    points = nerf.neural_points([matches[token].select(predictions[token])])
    out = nerf.render_camera(
        torch.as_tensor(cam.get('label_K', cam['K'])),
        torch.as_tensor(cam['cam2ego']), height, width, points)
    draw_rendered_semantics(
        labels['semantic'], out.semantics.numpy().reshape(height, width, -1),
        out.opacity.numpy().reshape(height, width), out_file,
        f'{token} {names[index]}')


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
        gt = (load_gt(gt_file).samples.get(sample['token'])
              if osp.exists(gt_file) else None)
        pred = (load_map_json(args.pred).samples.get(sample['token'])
                if args.pred else None)
        label_sets = _label_sets(args.labels or (), sample['token'])
    except (FileNotFoundError, ValueError, KeyError, IndexError) as e:
        sys.exit(f'error: {e}')
    if args.nerf_round:
        try:
            draw_round_rendering(sample, args.nerf_round, args.camera,
                                 args.out)
        except (FileNotFoundError, ValueError) as e:
            sys.exit(f'error: {e}')
    elif label_sets:
        if gt is None:
            sys.exit(f'error: --labels needs the GT file {gt_file}')
        draw_label_comparison(gt, label_sets, args.out)
    else:
        draw_frame(sample, gt, args.out, pred)
    print(f'written: {args.out} ({sample["token"]})')


if __name__ == '__main__':
    main()
