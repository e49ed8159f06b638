"""Users' own 2D labels: a folder the datasets read instead of the info
file's labels, checked on load and across each scene's frames, and the
weak labels made from it."""
import os
import os.path as osp
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest

from projects.maprf.datasets import BaseMapDataset


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    """A tiny synthetic world and a copy of its 2D labels in the users'
    layout, <dir>/<token>/<camera>_{semantic,instance}.png."""
    root = str(tmp_path_factory.mktemp('users') / 'syn')
    subprocess.run(
        [sys.executable, 'tools/create_data.py', 'synthetic', '--out', root,
         '--scenes', '1', '--val-scenes', '0', '--frames', '20',
         '--image-scale', '0.03'], check=True, capture_output=True)
    mine = osp.join(osp.dirname(root), 'my_labels')
    dataset = BaseMapDataset(root, 'infos/train.json', load_images=False,
                             load_labels2d=False)
    for i in range(len(dataset)):
        sample = dataset[i]
        os.makedirs(osp.join(mine, sample['token']))
        for cam, labels in zip(sample['cams'], sample['labels2d']):
            for kind in ('semantic', 'instance'):
                shutil.copy(labels[kind], osp.join(
                    mine, sample['token'], f'{cam["name"]}_{kind}.png'))
    return root, mine


def _tool(*args):
    return subprocess.run([sys.executable, *args], capture_output=True,
                          text=True)


def test_datasets_read_the_users_folder(world, tmp_path):
    root, mine = world
    own = str(tmp_path / 'own')
    shutil.copytree(mine, own)
    dataset = BaseMapDataset(root, 'infos/train.json', load_images=False,
                             labels2d_dir=own)
    token = dataset.data_list[3]['token']
    name = dataset.data_list[3]['cams'][0]['name']
    path = osp.join(own, token, f'{name}_semantic.png')
    marked = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    marked[0, 0] = 2  # a user's edit shows up
    cv2.imwrite(path, marked)
    assert dataset[3]['labels2d'][0]['semantic'][0, 0] == 2
    os.remove(path)
    with pytest.raises(FileNotFoundError, match='1 2D label files missing'):
        BaseMapDataset(root, 'infos/train.json', labels2d_dir=own)


def test_the_check_tool_finds_ids_that_change_class(world, tmp_path):
    root, mine = world
    out = _tool('tools/check_labels2d.py', root, '--labels2d', mine)
    assert out.returncode == 0, out.stderr
    assert 'ok: 20 frames' in out.stdout
    own = str(tmp_path / 'own')
    shutil.copytree(mine, own)
    dataset = BaseMapDataset(root, 'infos/train.json', load_images=False,
                             labels2d_dir=own)
    # relabel one instance's pixels with another class in one frame only
    for cam in dataset.data_list[10]['cams']:
        semantic = cv2.imread(cam['semantic'], cv2.IMREAD_UNCHANGED)
        instance = cv2.imread(cam['instance'], cv2.IMREAD_UNCHANGED)
        ids = np.unique(instance[(instance > 0) & (semantic == 2)])
        if len(ids):
            pixels = instance == ids[0]
            semantic[pixels] = 0
            cv2.imwrite(cam['semantic'], semantic)
            break
    out = _tool('tools/check_labels2d.py', root, '--labels2d', own)
    assert out.returncode == 1
    assert f'instance {ids[0]} is class 2' in out.stdout
    assert dataset.data_list[10]['token'] in out.stdout


def test_weak_labels_from_the_users_folder(world, tmp_path):
    root, mine = world
    labels = str(tmp_path / 'ipm.json')
    out = _tool('tools/make_labels.py', 'ipm', '--data', root,
                '--labels2d', mine, '--out', labels, '--quiet')
    assert out.returncode == 0, out.stderr
    assert 'written' in out.stdout and osp.getsize(labels) > 0
