"""NuScenesMapDataset serves a converted nuScenes root (the real scene-0061
keyframe and its 6 real images) as the sample contract."""
import numpy as np
import pytest

from projects.maprf.datasets import NuScenesMapDataset
from projects.maprf.data_preparation.nuscenes import (NuScenesSettings,
                                                      convert_nuscenes)
from projects.maprf.registry import DATASETS

pytest.importorskip('nuscenes')


@pytest.fixture(scope='module')
def data_root(nuscenes_root, tmp_path_factory):
    out = str(tmp_path_factory.mktemp('nuscenes_dataset'))
    convert_nuscenes(nuscenes_root['root'], 'v1.0-mini', out,
                     NuScenesSettings(image_scale=0.1), progress=False)
    return out


def test_samples(data_root):
    dataset = NuScenesMapDataset(data_root, 'train', num_points=20)
    assert len(dataset) == 1
    sample = dataset[0]
    assert sample['token'] == 'scene-0061/000' and sample['frame_index'] == 0
    assert sample['ego2global'].shape == (4, 4)
    assert len(sample['cams']) == len(sample['labels2d']) == 6
    front = sample['cams'][0]
    assert front['name'] == 'CAM_FRONT'
    assert front['image'].shape == (90, 160, 3)  # 1600 x 900 at 0.1
    assert front['image'].std() > 10  # a real, re-encoded image
    assert front['cam2ego'][0, 2] > 0.99
    # 2D labels at the camera's resolution, the image downscaled
    assert front['label_size'] == (1600, 900)
    assert np.isclose(front['label_K'][0, 0], front['K'][0, 0] * 10,
                      rtol=0.01)
    labels = sample['labels2d'][0]
    assert labels['semantic'].shape == (900, 1600)
    assert labels['instance'].dtype == np.int32
    assert (labels['semantic'] != 255).any()
    assert sample['neighbours'] == {'-2.0': None, '2.0': None}


def test_registry_and_errors(data_root, tmp_path):
    dataset = DATASETS.build(dict(type='NuScenesMapDataset',
                                  data_root=data_root, split='train',
                                  load_images=False))
    assert isinstance(dataset, NuScenesMapDataset)
    assert dataset[0]['cams'][0]['image'].endswith('CAM_FRONT.jpg')
    with pytest.raises(FileNotFoundError, match='create_data.py nuscenes'):
        NuScenesMapDataset(str(tmp_path), 'val')
