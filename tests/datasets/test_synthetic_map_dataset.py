"""The synthetic dataset class: it reads a root the preparation made
(and refuses a missing one or one made otherwise), the sample contract,
bad files, label sets, and no GT in samples."""
import json
import os
import shutil

import numpy as np
import pytest

from projects.maprf.data_preparation import (prepare_data_roots,
                                             prepare_synthetic)
from projects.maprf.datasets import SyntheticMapDataset
from projects.maprf.registry import DATASETS
from projects.maprf.structures import (GTAccessError, MapJSONSample,
                                       dump_map_json)

WORLD = dict(image_scale=0.03, frames=20)
SCENES = dict(train=1, val=1)


@pytest.fixture(scope='module')
def data_root(tmp_path_factory):
    root = str(tmp_path_factory.mktemp('synthetic'))
    prepare_synthetic(dict(data_root=root, world=WORLD, scenes=SCENES))
    return root


def test_a_root_not_made_yet_is_named_with_the_command(tmp_path):
    """The dataset generates nothing: a missing root is an error that
    says how to make it; the preparation makes it once."""
    root = str(tmp_path / 'fresh')
    with pytest.raises(FileNotFoundError, match='create_data.py') as info:
        SyntheticMapDataset(root, 'train', WORLD, dict(train=1))
    assert root in str(info.value)
    loader = dict(dataset=dict(type='SyntheticMapDataset', data_root=root,
                               world=WORLD, scenes=dict(train=1)))
    cfg = dict(train_dataloader=loader, val_dataloader=loader)
    assert prepare_data_roots(cfg) == [root]
    assert prepare_data_roots(cfg) == []  # made already
    assert len(SyntheticMapDataset(root, 'train', WORLD, dict(train=1),
                                   load_images=False)) == 20
    with pytest.raises(ValueError, match='other world settings'):
        prepare_synthetic(dict(loader['dataset'], seed=1))


def test_serves_the_contract(data_root):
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
    # 2D labels at 3 x the images' size, with their own intrinsics
    height, width = cam['image'].shape[:2]
    assert cam['label_size'] == (3 * width, 3 * height)
    assert labels['semantic'].shape == (3 * height, 3 * width)
    assert np.allclose(cam['label_K'][:2, :2], 3 * cam['K'][:2, :2])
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
    ], meta=dict(label_set='hand'), with_scores=False)
    with pytest.raises(ValueError, match=r"labels for 1 of the 20 frames "
                       r"of split 'train'"):
        SyntheticMapDataset(root, 'train', WORLD, SCENES, label_file=labels)
    dataset = SyntheticMapDataset(root, 'train', WORLD, SCENES,
                                  label_file=labels, min_label_coverage=0)
    assert dataset[2]['labels3d'].points.shape == (1, 20, 3)
    assert len(dataset[3]['labels3d']) == 0  # frames without labels
    dataset.set_label_file(None)
    assert 'labels3d' not in dataset[2]


def _label_set(path, dataset, **meta):
    """A label set with an entry for every frame and this meta."""
    dump_map_json(path, [
        MapJSONSample(info['token'], [0], [np.array([[0, 0, 0], [5, 0, 0.]])])
        for info in dataset.data_list
    ], meta=meta, with_scores=False)
    return path


def test_label_sets_made_otherwise_are_refused(data_root, tmp_path):
    dataset = SyntheticMapDataset(data_root, 'train', WORLD, SCENES)
    identity = dict(generator=dataset.data_meta['generator'],
                    seed=dataset.data_meta['seed'],
                    settings=dataset.data_meta['settings'])
    good = _label_set(str(tmp_path / 'good.json'), dataset, split='train',
                      label_set='ipm', generator=dict(mode='elevation'),
                      source=identity)
    dataset.set_label_file(good, dict(label_set='ipm',
                                      generator=dict(mode='elevation')))
    assert len(dataset[0]['labels3d']) == 1
    with pytest.raises(ValueError, match="generator.mode: recorded "
                       "'elevation', asked 'flat'") as info:
        dataset.set_label_file(good, dict(generator=dict(mode='flat')))
    assert good in str(info.value)
    other_split = _label_set(str(tmp_path / 'val.json'), dataset,
                             split='val', label_set='ipm')
    with pytest.raises(ValueError, match="split: recorded 'val', asked "
                       "'train'"):
        dataset.set_label_file(other_split)
    other_root = _label_set(str(tmp_path / 'other.json'), dataset,
                            label_set='ipm',
                            source=dict(identity, seed=identity['seed'] + 1))
    with pytest.raises(ValueError, match='source.seed'):
        dataset.set_label_file(other_root)
    with pytest.raises(ValueError, match="round: not recorded"):
        dataset.set_label_file(good, dict(round=1))


def test_weak_datasets_refuse_the_gt_and_oracle_sets(data_root, tmp_path):
    gt = os.path.join(data_root, 'gt', 'train.json')
    with pytest.raises(GTAccessError, match='weakly supervised dataset') as \
            info:  # refused before it is read
        SyntheticMapDataset(data_root, 'train', WORLD, SCENES, label_file=gt)
    assert gt in str(info.value)
    # a copy elsewhere keeps the GT's mark; one without it records no
    # weak labeller
    marked = str(tmp_path / 'labels.json')
    shutil.copy(gt, marked)
    with pytest.raises(GTAccessError, match=marked):
        SyntheticMapDataset(data_root, 'train', WORLD, SCENES,
                            label_file=marked)
    unmarked = str(tmp_path / 'unmarked.json')
    with open(gt) as f:
        raw = json.load(f)
    del raw['meta']['ground_truth']
    with open(unmarked, 'w') as f:
        json.dump(raw, f)
    with pytest.raises(ValueError, match='records no weak labeller') as info:
        SyntheticMapDataset(data_root, 'train', WORLD, SCENES,
                            label_file=unmarked)
    assert 'supervised=True' in str(info.value)
    dataset = SyntheticMapDataset(data_root, 'train', WORLD, SCENES,
                                  label_file=gt, supervised=True)
    assert len(dataset[0]['labels3d'])
    oracle = _label_set(str(tmp_path / 'oracle.json'), dataset,
                        label_set='nerf', oracle=dict(offset_xy=1.0))
    conditions = _label_set(str(tmp_path / 'conditions.json'), dataset,
                            label_set='oracle_conditions')
    weak = SyntheticMapDataset(data_root, 'train', WORLD, SCENES)
    for path in (oracle, conditions):
        with pytest.raises(ValueError, match='made from the 3D GT'):
            weak.set_label_file(path)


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
    with pytest.raises(ValueError, match='other world settings') as info:
        SyntheticMapDataset(root, 'train', dict(WORLD, terrain='flat'),
                            SCENES)
    assert "settings.terrain: recorded 'hilly', asked 'flat'" in str(
        info.value)
    with pytest.raises(ValueError, match='scenes'):
        SyntheticMapDataset(root, 'train', WORLD, dict(train=2, val=1))
    # a road feature stated on, as the root records it (all on)
    SyntheticMapDataset(root, 'train', dict(WORLD, features=dict(
        medians=True)), SCENES, load_images=False)


def test_info_files_without_label_sizes_still_load(tmp_path):
    """A data root written before labels had their own size: labels of the
    image's size, the image's intrinsics."""
    root = str(tmp_path / 'old')
    world = dict(WORLD, label_scale=1)
    prepare_synthetic(dict(data_root=root, world=world, scenes=dict(
        train=1)))
    path = os.path.join(root, 'infos', 'train.json')
    with open(path) as f:
        info = json.load(f)
    for frame in info['frames']:
        for cam in frame['cams']:
            for key in ('label_width', 'label_height', 'label_K'):
                del cam[key]
    with open(path, 'w') as f:
        json.dump(info, f)
    for load_images in (True, False):
        dataset = SyntheticMapDataset(root, 'train', world, dict(train=1),
                                      load_images=load_images)
        cam = dataset[0]['cams'][0]
        assert np.array_equal(cam['label_K'], cam['K'])
        assert cam['label_size'] == (info['frames'][0]['cams'][0]['width'],
                                     info['frames'][0]['cams'][0]['height'])
