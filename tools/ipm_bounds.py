"""Bounds of IPM label quality on a synthetic data root: what ideal ground
models would reach. An analysis: it reads the world's true surface and the
GT, so it evaluates labelers and is never one.

    python tools/ipm_bounds.py --data DIR [--split train]

Each scene is rebuilt from the data root's seed; every labelled pixel's ray
is cast onto the world's true height raster. From those true points, four
ideal label sets are fitted with the labelers' own fitting
(``fit_instances``):

- ``true_surface``: every pixel at its true point;
- ``ideal_planes``: the paper's horizontal plane per instance, at the median
  true height of the instance's pixels;
- ``ideal_drive_ground``: the drive's ground from the poses (the elevation
  mode's default model) raised by the instance's median true residual;
- ``ideal_tilted_planes``: a plane least-squares fitted to the instance's
  true points.

Prints one JSON line: BEV and 3D mAP of each set against the GT.
"""
import argparse
import json
import os.path as osp
import sys

import numpy as np
import torch

from projects.maprf.analysis import scene_true_surface, true_points
from projects.maprf.datasets import BaseMapDataset
from projects.maprf.data_preparation.synthetic.create import GENERATOR
from projects.maprf.evaluation import chamfer_ap, load_gt
from projects.maprf.geometry import intersect_rays_plane
from projects.maprf.label_generators import (GroundModel, IPMLabeler,
                                             fit_instances)
from projects.maprf.structures import LabelledRays, MapElements, MapJSONSample
from projects.maprf.utils import read_json

SETS = ('true_surface', 'ideal_planes', 'ideal_drive_ground',
        'ideal_tilted_planes')


def _on_plane(origins, directions, coef, max_distance=60.0):
    """Where rays meet z = a + b x + c y; (R, 3) points and (R,) hits."""
    t, hit = intersect_rays_plane(
        torch.from_numpy(origins), torch.from_numpy(directions),
        torch.tensor([-coef[1], -coef[2], 1.0], dtype=torch.float64),
        torch.tensor(float(coef[0]), dtype=torch.float64))
    t, hit = t.numpy(), hit.numpy() & (t.numpy() < max_distance)
    return origins + directions * np.where(hit, t, 0.0)[:, None], hit


def _frame_sets(sample, truth, labeler, surface):
    rays = LabelledRays.from_sample(sample)
    origins, directions = rays.origins, rays.directions
    classes, instances = rays.classes, rays.instances
    pose = np.asarray(sample['ego2global'], np.float64)
    true, hit = true_points(origins, directions, pose, truth)
    world = true @ pose[:3, :3].T + pose[:3, 3]
    residual = world[:, 2] - surface.sample(torch.from_numpy(
        world[:, :2])).numpy()
    ground = GroundModel(pose, 0.0, surface)
    out = {name: (np.zeros_like(true), np.zeros(len(true), bool))
           for name in SETS}
    out['true_surface'] = (true, hit)
    for inst in np.unique(instances):
        rows = np.flatnonzero(instances == inst)
        known = rows[hit[rows]]
        if len(known) < 3:
            continue
        o, d = origins[rows], directions[rows]
        height = np.median(true[known, 2])
        for name, (p, h) in (
                ('ideal_planes', _on_plane(o, d, (height, 0.0, 0.0))),
                ('ideal_tilted_planes', _on_plane(o, d, np.linalg.lstsq(
                    np.column_stack([np.ones(len(known)), true[known, :2]]),
                    true[known, 2], rcond=None)[0]))):
            out[name][0][rows], out[name][1][rows] = p, h
        p, h = ground.cast(o, d, [np.median(residual[known])])
        out['ideal_drive_ground'][0][rows] = p[0]
        out['ideal_drive_ground'][1][rows] = h[0]
    elements = {}
    for name, (points, ok) in out.items():
        elements[name] = (fit_instances(points[ok], instances[ok],
                                        classes[ok], labeler.pc_range)
                          if ok.any() else MapElements.empty(20, 3))
    return elements


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--data', required=True, help='a synthetic data root')
    parser.add_argument('--split', default='train')
    args = parser.parse_args(argv)
    meta_file = osp.join(args.data, 'meta.json')
    try:
        meta = read_json(meta_file, 'data root description')
        if meta.get('generator') != GENERATOR:
            raise ValueError(f'{meta_file}: not a synthetic data root (made '
                             f'by {meta.get("generator")!r})')
        dataset = BaseMapDataset(args.data,
                                 osp.join('infos', f'{args.split}.json'),
                                 load_images=False)
        gt = load_gt(osp.join(args.data, 'gt', f'{args.split}.json')).samples
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f'error: {e}')
    labeler = IPMLabeler(ground_height=0.0)  # the synthetic ego origin
    labels = {name: {} for name in SETS}
    scenes = {}
    for info in dataset.data_list:
        scenes.setdefault(info['scene'], []).append(info)
    for scene, infos in scenes.items():
        truth = scene_true_surface(meta, args.split, scene)
        infos = sorted(infos, key=lambda i: i['frame_index'])
        surface = labeler.scene_surface(np.array([i['ego2global']
                                                  for i in infos]))
        for info in infos:
            sample = dataset[dataset.index_of(info['token'])]
            for name, elements in _frame_sets(sample, truth, labeler,
                                              surface).items():
                labels[name][info['token']] = MapJSONSample.from_elements(
                    info['token'], elements)
        print(f'{scene}: done', file=sys.stderr)
    figures = dict(data=args.data, split=args.split, frames=len(dataset))
    for name, samples in labels.items():
        for dims, space in ((2, 'bev'), (3, '3d')):
            figures[f'{name}_{space}_mAP'] = round(
                chamfer_ap(samples, gt, dims=dims).mAP, 4)
    print(json.dumps(figures))


if __name__ == '__main__':
    main()
