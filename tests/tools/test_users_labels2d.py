"""Users' own 2D labels: a folder the datasets read instead of the info
file's labels, checked on load and across each scene's frames, and the
weak labels made from it, where a user's edit shows."""
import collections
import json
import os
import os.path as osp
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest

from projects.maprf.datasets import BaseMapDataset
from projects.maprf.structures import NO_CLASS, NO_INSTANCE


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


def _elements(label_file):
    """Token -> the frame's elements as a multiset of JSON strings."""
    with open(label_file) as f:
        samples = json.load(f)['samples']
    return {s['token']: collections.Counter(
        json.dumps(e, sort_keys=True) for e in s['elements'])
        for s in samples}


def _erase_largest_divider(cams):
    """Erases, in every camera of a frame, the divider instance with the
    most labelled pixels in the frame (class and instance both cleared).

    Args:
        cams (list[dict]): the frame's cameras, ``semantic`` and
            ``instance`` the paths of their label files.
    """
    labels = [(cv2.imread(c['semantic'], cv2.IMREAD_UNCHANGED),
               cv2.imread(c['instance'], cv2.IMREAD_UNCHANGED))
              for c in cams]
    ids = np.concatenate([i[s == 0] for s, i in labels])
    ids, counts = np.unique(ids[ids != NO_INSTANCE], return_counts=True)
    erased = ids[np.argmax(counts)]
    for cam, (semantic, instance) in zip(cams, labels):
        pixels = instance == erased
        semantic[pixels], instance[pixels] = NO_CLASS, NO_INSTANCE
        cv2.imwrite(cam['semantic'], semantic)
        cv2.imwrite(cam['instance'], instance)


def test_weak_labels_follow_an_edit_of_the_users_folder(world, tmp_path):
    """One divider erased from every camera of frame 10 of the user's
    folder: ``make_labels --labels2d`` loses that frame's element of it,
    and nothing else changes (frame 10 is no frame's neighbour, where the
    elevation search would look at it)."""
    root, mine = world
    own = str(tmp_path / 'own')
    shutil.copytree(mine, own)
    dataset = BaseMapDataset(root, 'infos/train.json', load_images=False,
                             load_labels2d=False, labels2d_dir=own)
    edited = dataset.data_list[10]
    token = edited['token']
    assert not any(token in f['neighbours'].values()
                   for f in dataset.data_list)
    _erase_largest_divider(edited['cams'])
    sets = []
    for folder in (mine, own):
        labels = str(tmp_path / f'{osp.basename(folder)}.json')
        out = _tool('tools/make_labels.py', 'ipm', '--data', root,
                    '--labels2d', folder, '--out', labels, '--quiet')
        assert out.returncode == 0, out.stderr
        assert 'written' in out.stdout
        sets.append(_elements(labels))
    before, after = sets
    assert list(before) == list(after) == [f['token']
                                           for f in dataset.data_list]
    removed = before[token] - after[token]
    assert not after[token] - before[token]  # the rest of the frame as it was
    assert [json.loads(e)['label'] for e in removed.elements()] == [
        'divider']
    assert {t: e for t, e in before.items() if t != token} == {
        t: e for t, e in after.items() if t != token}
