"""What each of the synthetic world's harder road features costs a map
model: trains the same config on worlds with one feature switched off in
turn (:class:`RoadFeatures`), one with them all off and one with them all
on, each in its own data root (made on first use), and prints one JSON
line per variant with its final val Chamfer AP, then a table.

    python tools/world_ablation.py configs/mapqr/mapqr_tiny_synthetic_gt.py \\
        --root data/world_ablation --work-dir work_dirs/world_ablation \\
        --train-scenes 20 --epochs 4

The model's own sizes are measured the same way, on one world variant
with ``--cfg-options`` and a ``--tag`` naming the run (``--world`` changes
the world too, in a data root of that tag):

    python tools/world_ablation.py configs/mapqr/mapqr_tiny_synthetic_gt.py \\
        --root data/world_ablation --work-dir work_dirs/world_ablation \\
        --variants all_on --tag bev50x100 \\
        --cfg-options "model.bev_encoder.bev_size=(50,100)"

A variant already trained (its work dir holds ``final.json``) is not
trained again; a killed one starts over. The worlds draw the same random
numbers whichever features are off, so the variants hold the same scenes
but for the feature.
"""
import argparse
import glob
import json
import os
import os.path as osp
import subprocess
import sys
from dataclasses import fields

sys.path.insert(0, osp.dirname(osp.dirname(osp.abspath(__file__))))

from projects.maprf.data_preparation.synthetic.road_features import \
    RoadFeatures  # noqa: E402
from projects.maprf.utils import dump_json_atomic  # noqa: E402

FEATURES = [f.name for f in fields(RoadFeatures)]
KEYS = ('mAP', 'divider_AP', 'ped_crossing_AP', 'boundary_AP')


def variants(names):
    """(name, features switched off) of each variant asked for."""
    table = {'all_on': {}, 'all_off': {f: False for f in FEATURES}}
    table.update({f'no_{f}': {f: False} for f in FEATURES})
    unknown = [n for n in names if n not in table]
    if unknown:
        raise SystemExit(f'unknown variants {unknown}; known: {list(table)}')
    return [(n, table[n]) for n in names]


def cfg_options(root, features, world, train_scenes, val_scenes, epochs):
    """The ``--cfg-options`` that point a synthetic config at a variant's
    world (``world``: more ``WorldSettings`` fields as KEY=VALUE strings)
    and shorten its schedule."""
    options = [f'train_cfg.max_epochs={epochs}',
               f'train_cfg.val_interval={epochs}',
               f'default_hooks.checkpoint.interval={epochs}',
               f'param_scheduler.1.end={epochs}',
               f'param_scheduler.1.T_max={epochs}',
               f'val_evaluator.gt_file={root}/gt/val.json',
               f'train_dataloader.dataset.label_file={root}/gt/train.json']
    for loader in ('train_dataloader', 'val_dataloader'):
        options += [f'{loader}.dataset.data_root={root}',
                    f'{loader}.dataset.scenes.train={train_scenes}',
                    f'{loader}.dataset.scenes.val={val_scenes}']
        options += [f'{loader}.dataset.world.features.{f}=False'
                    for f in features]
        options += [f'{loader}.dataset.world.{kv}' for kv in world]
    return options


def final_metrics(work_dir):
    """The last validation's Chamfer AP (BEV and 3D) of a run."""
    runs = sorted(glob.glob(osp.join(work_dir, '*', 'vis_data',
                                     'scalars.json')))
    if not runs:
        raise RuntimeError(f'{work_dir}: no scalars.json: did it train?')
    last = None
    with open(runs[-1]) as f:
        for line in f:
            record = json.loads(line)
            if 'chamfer/3d/mAP' in record:
                last = record
    if last is None:
        raise RuntimeError(f'{runs[-1]}: no validation logged')
    return {f'{dims}/{k}': round(last[f'chamfer/{dims}/{k}'], 4)
            for dims in ('bev', '3d') for k in KEYS}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('config', help='a synthetic-world training config')
    parser.add_argument('--root', required=True,
                        help='folder of the variants\' data roots')
    parser.add_argument('--work-dir', required=True,
                        help='folder of the variants\' work dirs')
    parser.add_argument('--variants', nargs='+',
                        default=['all_on'] + [f'no_{f}' for f in FEATURES]
                        + ['all_off'],
                        help='all_on, all_off or no_<feature>, feature one '
                        f'of {FEATURES}')
    parser.add_argument('--train-scenes', type=int, default=20)
    parser.add_argument('--val-scenes', type=int, default=8)
    parser.add_argument('--epochs', type=int, default=4)
    parser.add_argument('--cfg-options', nargs='*', default=[],
                        help='more overrides for every variant')
    parser.add_argument('--world', nargs='*', default=[],
                        help='more world settings (KEY=VALUE) for every '
                        'variant; needs --tag')
    parser.add_argument('--tag', default='',
                        help='names the runs (and, with --world, their '
                        'data roots): <variant>-<tag>')
    args = parser.parse_args()
    if args.world and not args.tag:
        parser.error('--world needs a --tag for its data roots')
    rows = []
    for variant, features in variants(args.variants):
        name = f'{variant}-{args.tag}' if args.tag else variant
        work_dir = osp.join(args.work_dir, name)
        root = osp.join(args.root, name if args.world else variant)
        done = osp.join(work_dir, 'final.json')
        if not osp.exists(done):
            command = [sys.executable, 'tools/train.py', args.config,
                       '--work-dir', work_dir, '--cfg-options',
                       *cfg_options(root, features, args.world,
                                    args.train_scenes, args.val_scenes,
                                    args.epochs), *args.cfg_options]
            print(f'[{name}] {" ".join(command)}', flush=True)
            subprocess.run(command, check=True)
            os.makedirs(work_dir, exist_ok=True)
            dump_json_atomic(dict(variant=name, off=features,
                                  world=args.world,
                                  options=args.cfg_options,
                                  **final_metrics(work_dir)), done)
        with open(done) as f:
            rows.append(json.load(f))
        print(json.dumps(rows[-1]), flush=True)
    print('\n| variant | 3D mAP | divider | ped_crossing | boundary | '
          'BEV mAP |\n|---|---|---|---|---|---|')
    for r in rows:
        print(f"| {r['variant']} | {r['3d/mAP']:.3f} | "
              f"{r['3d/divider_AP']:.3f} | {r['3d/ped_crossing_AP']:.3f} | "
              f"{r['3d/boundary_AP']:.3f} | {r['bev/mAP']:.3f} |")


if __name__ == '__main__':
    main()
