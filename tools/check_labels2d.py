"""Checks a split's 2D labels, the dataset's own or a folder of users'
own: every camera's pair as the datasets check it on load (sizes, class
ids, ids under two classes), and across the frames of each scene (an
instance id keeps one class).

    python tools/check_labels2d.py DATA_ROOT [--split train]
        [--labels2d DIR]

``--labels2d``: users' labels, ``DIR/<token>/<camera>_semantic.png`` and
``_instance.png`` (docs/data.md). Exits with status 1 and the problems if
any are found.
"""
import argparse
import os.path as osp
import sys

from tqdm import tqdm

from projects.maprf.datasets import BaseMapDataset
from projects.maprf.datasets.label_checks import SceneInstanceCheck


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('data_root', help='a MapRF data root')
    parser.add_argument('--split', default='train')
    parser.add_argument('--labels2d', help="a folder of users' own 2D "
                        'labels to check instead of the info file\'s')
    args = parser.parse_args(argv)
    check = SceneInstanceCheck()
    problems = check.problems
    try:
        dataset = BaseMapDataset(args.data_root,
                                 osp.join('infos', f'{args.split}.json'),
                                 load_images=False,
                                 labels2d_dir=args.labels2d)
    except (FileNotFoundError, ValueError) as e:
        sys.exit(f'error: {e}')
    cameras = 0
    for index in tqdm(range(len(dataset)), desc='frames', unit='frame'):
        try:
            sample = dataset[index]
        except (FileNotFoundError, ValueError) as e:
            problems.append(str(e))
            continue
        for cam, labels in zip(sample['cams'], sample['labels2d']):
            cameras += 1
            check.add(sample['scene'], labels['semantic'],
                      labels['instance'],
                      f'{sample["token"]} {cam["name"]}')
    if problems:
        print('\n'.join(problems))
        sys.exit(f'{len(problems)} problems in {len(dataset)} frames')
    print(f'ok: {len(dataset)} frames, {cameras} camera label pairs, '
          f'{check.instances} instances consistent within their scenes')


if __name__ == '__main__':
    main()
