"""PackMapInputs: stacked images, intrinsics that follow a resize, 2D
labels at their own size (or resized so thin lines survive), clear
errors."""
import numpy as np
import pytest
import torch

from projects.maprf.datasets import PackMapInputs
from projects.maprf.datasets.transforms import resize_semantic
from projects.maprf.geometry import project_points, scale_intrinsics
from projects.maprf.structures import MapElements, MapSample

K = np.array([[50.0, 0, 39.5], [0, 50.0, 19.5], [0, 0, 1]])
CAM2EGO = np.array([[0.0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 1.5],
                    [0, 0, 0, 1]])


def _sample(sizes=((40, 80), (40, 80)), labels=True, label_scale=1):
    cams, labels2d = [], []
    for i, (h, w) in enumerate(sizes):
        cams.append(dict(name=f'cam{i}', image=np.zeros((h, w, 3), np.uint8),
                         K=K, cam2ego=CAM2EGO))
        if label_scale != 1:
            cams[-1]['label_K'] = scale_intrinsics(
                torch.as_tensor(K), label_scale, label_scale).numpy()
            h, w = h * label_scale, w * label_scale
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
    assert sample.semantic.shape == (2, 40, 80)  # the labels' own size
    # a point projects to the same relative image position
    point = torch.tensor([[10.0, 1.0, 0.0]])
    uv, _ = project_points(point.double(), torch.as_tensor(K),
                           torch.as_tensor(CAM2EGO))
    uv_small, _ = project_points(point, sample.K[0], sample.cam2ego[0])
    assert torch.allclose((uv_small + 0.5) * 2, (uv + 0.5).float(),
                          atol=1e-4)
    # resizing keeps class ids
    out = PackMapInputs(label_size=(20, 40))(_sample())
    assert set(np.unique(out['data_samples'].semantic.numpy())) == {1, 255}


def test_labels_larger_than_the_images():
    out = PackMapInputs()(_sample(label_scale=3))
    assert out['inputs'].shape == (2, 3, 40, 80)
    assert out['data_samples'].semantic.shape == (2, 120, 240)
    assert out['data_samples'].image_size == (40, 80)
    # labels of another camera (or another field of view) are refused
    sample = _sample(label_scale=3)
    sample['cams'][1]['label_K'] = sample['cams'][1]['label_K'] * 1.1
    with pytest.raises(ValueError, match="s/0 cam1: the 2D labels .* do not "
                       "cover the image's field of view"):
        PackMapInputs()(sample)


def test_resizing_keeps_thin_lines():
    semantic = np.full((90, 120), 255, np.uint8)
    semantic[44, :] = 2  # a one-pixel boundary
    semantic[:, 60] = 0  # crossed by a one-pixel divider
    small = resize_semantic(semantic, (30, 40))
    assert (small == 2).sum(1).max() == 39  # every column but the divider's
    assert (small[:, 20] == 0).all()  # the divider wins where they cross
    big = resize_semantic(semantic, (180, 240))
    assert (big == 2).sum() == 2 * 238 and set(np.unique(big)) == {0, 2, 255}


def test_mixed_sizes_need_a_common_size():
    with pytest.raises(ValueError, match='image_size'):
        PackMapInputs(label_size=(40, 80))(_sample(sizes=((40, 80),
                                                          (80, 40))))
    with pytest.raises(ValueError, match='label_size'):
        PackMapInputs(image_size=(30, 60))(_sample(sizes=((40, 80),
                                                          (80, 40))))
    out = PackMapInputs(image_size=(30, 60), label_size=(40, 80))(
        _sample(sizes=((40, 80), (80, 40))))
    assert out['inputs'].shape == (2, 3, 30, 60)
    assert out['data_samples'].semantic.shape == (2, 40, 80)
