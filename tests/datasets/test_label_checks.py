"""2D label checks: every bad pair is refused with its name; good pairs
pass; the dataset checks what it reads."""
import os.path as osp

import cv2
import numpy as np
import pytest

from projects.maprf.data_preparation import prepare_synthetic
from projects.maprf.datasets import SyntheticMapDataset
from projects.maprf.datasets.label_checks import check_labels2d


def _pair():
    semantic = np.full((6, 8), 255, np.uint8)
    instance = np.zeros((6, 8), np.uint16)
    semantic[1, :] = 0
    instance[1, :] = 3
    semantic[4, 2:5] = 2
    instance[4, 2:5] = 7
    return semantic, instance


def test_a_good_pair_passes():
    semantic, instance = _pair()
    check_labels2d(semantic, instance, 3, 'cam', size=(8, 6))
    semantic[0, 0] = 1  # a labelled pixel without an instance is allowed
    check_labels2d(semantic, instance, 3, 'cam')


def _narrower(semantic, instance):
    return semantic[:, :7], instance


def _three_channels(semantic, instance):
    return semantic, instance[..., None].repeat(3, 2)


def _unknown_class(semantic, instance):
    semantic[2, 2] = 5
    return semantic, instance


def _shared_instance(semantic, instance):
    semantic[4, 2] = 0  # instance 7 is a boundary elsewhere
    return semantic, instance


@pytest.mark.parametrize('break_it, message', [
    (_narrower, 'sizes differ'),
    (_three_channels, 'single-channel'),
    (_unknown_class, r'unknown class ids \[5\]'),
    (_shared_instance, r'instance ids \[7\]'),
])
def test_bad_pairs_are_named(break_it, message):
    semantic, instance = break_it(*_pair())
    with pytest.raises(ValueError, match=message) as error:
        check_labels2d(semantic, instance, 3, 'frame/001 CAM_FRONT')
    assert 'frame/001 CAM_FRONT' in str(error.value)


def test_the_label_size_is_checked():
    semantic, instance = _pair()
    with pytest.raises(ValueError, match='label intrinsics are for 16x12'):
        check_labels2d(semantic, instance, 3, 'cam', size=(16, 12))


def test_the_dataset_checks_what_it_reads(tmp_path):
    root = str(tmp_path / 'syn')
    world = dict(image_scale=0.03, frames=20)
    prepare_synthetic(dict(data_root=root, world=world,
                           scenes=dict(train=1)))
    dataset = SyntheticMapDataset(root, 'train', world, dict(train=1))
    cam = dataset.data_list[4]['cams'][1]
    semantic = cv2.imread(cam['semantic'], cv2.IMREAD_UNCHANGED)
    semantic[0, 0] = 9
    cv2.imwrite(cam['semantic'], semantic)
    with pytest.raises(ValueError) as error:
        dataset[4]
    text = str(error.value)
    assert 'unknown class ids [9]' in text
    assert cam['name'] in text and osp.basename(cam['semantic']) in text
    dataset[3]  # the other frames still load
    # labels of the image's size where the info file says 3 x
    image = cv2.imread(dataset.data_list[3]['cams'][0]['image'])
    cam = dataset.data_list[3]['cams'][0]
    for key in ('semantic', 'instance'):
        labels = cv2.imread(cam[key], cv2.IMREAD_UNCHANGED)
        cv2.imwrite(cam[key], cv2.resize(labels, image.shape[1::-1],
                                         interpolation=cv2.INTER_NEAREST))
    with pytest.raises(ValueError, match=f'labels are {image.shape[1]}x'
                       f'{image.shape[0]}, the camera\'s label intrinsics '
                       f'are for {3 * image.shape[1]}x{3 * image.shape[0]}'):
        dataset[3]
