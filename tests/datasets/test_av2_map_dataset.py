"""AV2MapDataset serves a converted AV2 root as the sample contract (with
placeholder images: no AV2 camera image is public)."""
import json
import os.path as osp

import cv2
import numpy as np
import pytest

pytest.importorskip('av2')

from projects.maprf.datasets import AV2MapDataset  # noqa: E402
from projects.maprf.data_preparation.av2 import (  # noqa
    AV2Settings, convert_av2)
from projects.maprf.registry import DATASETS  # noqa: E402

LOG_ID = '7fab2350-7eaf-3b7e-a39d-6937a4c1bede'


@pytest.fixture(scope='module')
def data_root(av2_root, tmp_path_factory):
    out = str(tmp_path_factory.mktemp('av2_dataset'))
    convert_av2(av2_root, out, AV2Settings(images=False, image_scale=0.05),
                progress=False)
    with open(osp.join(out, 'infos', 'val.json')) as f:
        for frame in json.load(f)['frames']:
            for cam in frame['cams']:  # placeholder images
                image = np.full((cam['height'], cam['width'], 3), 90,
                                np.uint8)
                assert cv2.imwrite(osp.join(out, cam['image']), image)
    return out


def test_samples(data_root):
    dataset = AV2MapDataset(data_root, 'val')
    assert len(dataset) == 2
    sample = dataset[1]
    assert sample['token'] == f'{LOG_ID}/001' and sample['frame_index'] == 1
    assert sample['ego2global'].shape == (4, 4)
    assert len(sample['cams']) == len(sample['labels2d']) == 7
    front = sample['cams'][0]
    assert front['name'] == 'ring_front_center'
    assert front['image'].shape == (102, 78, 3)  # 2048 x 1550 portrait
    assert front['K'].shape == (3, 3) and front['cam2ego'].shape == (4, 4)
    # the camera looks forward: its optical axis is the ego's x axis
    assert front['cam2ego'][0, 2] > 0.99
    # 2D labels at the cameras' resolution, the image downscaled
    assert front['label_size'] == (1550, 2048)
    assert np.isclose(front['label_K'][0, 0], front['K'][0, 0] * 1550 / 78,
                      rtol=0.01)
    labels = sample['labels2d'][1]
    assert labels['semantic'].shape == (1550, 2048)
    assert labels['instance'].dtype == np.int32
    assert (labels['semantic'] != 255).any()


def test_registry_and_errors(data_root, tmp_path):
    dataset = DATASETS.build(dict(type='AV2MapDataset', data_root=data_root,
                                  split='val', load_images=False))
    assert isinstance(dataset, AV2MapDataset)
    with pytest.raises(FileNotFoundError, match='create_data.py av2'):
        AV2MapDataset(str(tmp_path), 'val')
