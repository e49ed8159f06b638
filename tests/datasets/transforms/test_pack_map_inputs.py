"""PackMapInputs: stacked images, intrinsics that follow a resize, 2D
labels resized nearest, clear errors."""
import numpy as np
import pytest
import torch

from projects.maprf.datasets import PackMapInputs
from projects.maprf.geometry import project_points
from projects.maprf.structures import MapElements, MapSample

K = np.array([[50.0, 0, 39.5], [0, 50.0, 19.5], [0, 0, 1]])
CAM2EGO = np.array([[0.0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 1.5],
                    [0, 0, 0, 1]])


def _sample(sizes=((40, 80), (40, 80)), labels=True):
    cams, labels2d = [], []
    for i, (h, w) in enumerate(sizes):
        cams.append(dict(name=f'cam{i}', image=np.zeros((h, w, 3), np.uint8),
                         K=K, cam2ego=CAM2EGO))
        semantic = np.full((h, w), 255, np.uint8)
        semantic[h // 2:, :w // 2] = 1
        labels2d.append(dict(semantic=semantic,
                             instance=np.zeros((h, w), np.int32)))
    sample = dict(token='s/0', cams=cams,
                  labels3d=MapElements.empty(20))
    if labels:
        sample['labels2d'] = labels2d
    return sample


def test_packs_images_and_the_frame():
    out = PackMapInputs()(_sample())
    assert out['inputs'].shape == (2, 3, 40, 80)
    assert out['inputs'].dtype == torch.uint8
    sample = out['data_samples']
    assert isinstance(sample, MapSample)
    assert sample.image_size == (40, 80) and sample.K.shape == (2, 3, 3)
    assert sample.semantic.shape == (2, 40, 80)
    assert len(sample.labels3d) == 0
    assert PackMapInputs()(_sample(labels=False))[
        'data_samples'].semantic is None


def test_resizing_keeps_the_geometry():
    out = PackMapInputs(image_size=(20, 40))(_sample())
    sample = out['data_samples']
    assert out['inputs'].shape == (2, 3, 20, 40)
    assert sample.semantic.shape == (2, 20, 40)
    # a point projects to the same relative image position
    point = torch.tensor([[10.0, 1.0, 0.0]])
    uv, _ = project_points(point.double(), torch.as_tensor(K),
                           torch.as_tensor(CAM2EGO))
    uv_small, _ = project_points(point, sample.K[0], sample.cam2ego[0])
    assert torch.allclose((uv_small + 0.5) * 2, (uv + 0.5).float(),
                          atol=1e-4)
    # nearest resize keeps class ids
    assert set(np.unique(sample.semantic.numpy())) <= {1, 255}


def test_mixed_sizes_need_a_common_size():
    with pytest.raises(ValueError, match='image_size'):
        PackMapInputs()(_sample(sizes=((40, 80), (80, 40))))
    out = PackMapInputs(image_size=(30, 60))(_sample(sizes=((40, 80),
                                                            (80, 40))))
    assert out['inputs'].shape == (2, 3, 30, 60)
