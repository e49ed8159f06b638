"""The synthetic dataset class: made on first use, the sample contract,
bad files, label sets, and no GT in samples."""
import os
import shutil

import numpy as np
import pytest

from projects.maprf.datasets import SyntheticMapDataset
from projects.maprf.registry import DATASETS
from projects.maprf.structures import (MapJSONSample, dump_map_json)

WORLD = dict(image_scale=0.03, frames=20)
SCENES = dict(train=1, val=1)


@pytest.fixture(scope='module')
def data_root(tmp_path_factory):
    root = str(tmp_path_factory.mktemp('synthetic'))
    SyntheticMapDataset(root, 'train', WORLD, SCENES)
    return root


def test_first_use_generates_and_serves_the_contract(data_root):
    dataset = DATASETS.build(
        dict(type='SyntheticMapDataset', data_root=data_root, split='val',
             world=WORLD, scenes=SCENES))
    assert len(dataset) == 20
    sample = dataset[3]
    assert sample['token'] == 'syn-val-0000/003'
    assert sample['scene'] == 'syn-val-0000' and sample['frame_index'] == 3
    assert sample['ego2global'].shape == (4, 4)
    assert len(sample['cams']) == 6 == len(sample['labels2d'])
    cam, labels = sample['cams'][0], sample['labels2d'][0]
    assert cam['image'].dtype == np.uint8 and cam['image'].shape[2] == 3
    assert cam['K'].shape == (3, 3) and cam['cam2ego'].shape == (4, 4)
    assert labels['semantic'].shape == cam['image'].shape[:2]
    assert labels['instance'].dtype == np.int32
    assert set(np.unique(labels['semantic'])) <= {0, 1, 2, 255}
    assert sample['neighbours']['2.0'] == 'syn-val-0000/019'
    assert 'labels3d' not in sample


def test_instance_ids_are_consistent_across_frames(data_root):
    dataset = SyntheticMapDataset(data_root, 'train', WORLD, SCENES)
    classes = {}
    for i in range(0, 20, 4):
        for labels in dataset[i]['labels2d']:
            ids, sem = labels['instance'], labels['semantic']
            for instance in np.unique(ids[ids > 0]):
                kinds = set(np.unique(sem[ids == instance]))
                classes.setdefault(int(instance), set()).update(kinds)
    assert classes
    assert all(len(kinds) == 1 for kinds in classes.values())


def test_label_set_and_no_gt_needed(data_root, tmp_path):
    root = str(tmp_path / 'copy')
    shutil.copytree(data_root, root)
    shutil.rmtree(os.path.join(root, 'gt'))  # the firewall: no GT needed
    labels = str(tmp_path / 'labels.json')
    dump_map_json(labels, [
        MapJSONSample('syn-train-0000/002', [0],
                      [np.array([[0, 0, 0], [5, 0, 0.]])])
    ], with_scores=False)
    dataset = SyntheticMapDataset(root, 'train', WORLD, SCENES,
                                  label_file=labels)
    assert dataset[2]['labels3d'].points.shape == (1, 20, 3)
    assert len(dataset[3]['labels3d']) == 0  # frames without labels
    dataset.set_label_file(None)
    assert 'labels3d' not in dataset[2]


def test_missing_and_truncated_files_are_named(data_root, tmp_path):
    root = str(tmp_path / 'copy')
    shutil.copytree(data_root, root)
    dataset = SyntheticMapDataset(root, 'train', WORLD, SCENES)
    image = dataset.data_list[1]['cams'][2]['image']
    data = open(image, 'rb').read()
    open(image, 'wb').write(data[:len(data) // 2])
    with pytest.raises(ValueError, match='truncated') as info:
        dataset[1]
    assert image in str(info.value)
    assert dataset.data_list[1]['token'] in str(info.value)
    semantic = dataset.data_list[4]['cams'][0]['semantic']
    os.remove(semantic)
    with pytest.raises(FileNotFoundError) as info:
        dataset[4]
    assert semantic in str(info.value)
    missing = dataset.data_list[5]['cams'][3]
    os.remove(missing['image'])  # a missing camera image
    with pytest.raises(FileNotFoundError) as info:
        dataset[5]
    assert missing['image'] in str(info.value)
    assert missing['name'] in str(info.value)
    with pytest.raises(ValueError, match='other world settings'):
        SyntheticMapDataset(root, 'train', dict(WORLD, terrain='flat'),
                            SCENES)
