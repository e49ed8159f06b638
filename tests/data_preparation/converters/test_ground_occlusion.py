"""The ground hides 2D labels behind a crest: the distance grid of a
camera and the labels drawn with it."""
import numpy as np
import pytest
import torch

from projects.maprf.data_preparation.converters import (CameraRig,
                                                        ground_distances,
                                                        occlusion_rig,
                                                        project_labels,
                                                        scale_rig)
from projects.maprf.geometry import HeightField, pixel_rays
from projects.maprf.structures.labels2d import NO_CLASS

#: OpenCV camera looking along the ego's +x, 1.5 m up.
_CAM2EGO = np.array([[0.0, 0, 1, 0], [-1, 0, 0, 0], [0, -1, 0, 1.5],
                     [0, 0, 0, 1]])


def _rig(width=160, height=120):
    f = width / 2.0
    K = np.array([[f, 0, (width - 1) / 2], [0, f, (height - 1) / 2],
                  [0, 0, 1]])
    return CameraRig(['front'], np.array([[width, height]]), K[None],
                     _CAM2EGO[None])


def test_the_grid_is_the_rig_at_the_width_asked_for():
    rig = CameraRig(['a', 'b'], np.array([[2048, 1550], [1550, 2048]]),
                    np.repeat(_rig().K, 2, 0), np.repeat(_CAM2EGO[None], 2,
                                                         0))
    grid = occlusion_rig(rig, 128)
    assert grid.sizes.max() == 128 and tuple(grid.sizes[1]) == (97, 128)
    assert np.array_equal(grid.cam2ego, rig.cam2ego)
    small = scale_rig(rig, 0.03)  # already coarser than 128: kept
    assert np.array_equal(occlusion_rig(small, 128).sizes, small.sizes)
    assert occlusion_rig(rig, 0) is None
    with pytest.raises(ValueError, match='>= 0'):
        occlusion_rig(rig, -1)


def test_labels_behind_a_crest_are_not_drawn():
    x = torch.arange(400) * 0.25 - 50  # a 3 m ridge across x = 20 m
    ridge = 3.0 * torch.exp(-((x - 20.0) / 3.0)**2)
    field = HeightField(ridge[None, :].repeat(400, 1),
                        torch.tensor([-50.0, -50.0]), 0.25)
    ego2global = np.eye(4)
    rig = _rig()
    near = np.array([[8.0, -1.0, 0.0], [8.0, 1.0, 0.0]])  # before it
    far = np.array([[32.0, -1.0, 0.0], [32.0, 1.0, 0.0]])  # behind it
    elements = [(1, 0, near), (2, 0, far)]
    grid = occlusion_rig(rig, 64)
    distances = ground_distances(field, grid, ego2global)
    assert distances[0].shape == (48, 64)
    _, seen = project_labels(elements, rig)
    _, hidden = project_labels(elements, rig, distances)
    assert (seen[0] == 2).sum() > 10  # drawn where nothing hides it
    assert (hidden[0] == 2).sum() == 0  # hidden by the ridge
    assert (hidden[0] == 1).sum() == (seen[0] == 1).sum() > 10
    flat = HeightField(torch.zeros(400, 400), torch.tensor([-50.0, -50.0]),
                       0.25)
    distances = ground_distances(flat, grid, ego2global)[0]
    o, d = pixel_rays(torch.from_numpy(grid.K[0]).float(),
                      torch.from_numpy(grid.cam2ego[0]).float(), 48, 64)
    exact = (1.5 / -d[..., 2]).numpy()  # the flat ground, 1.5 m below
    foot = (o + d * torch.from_numpy(exact)[..., None]).numpy()
    inside = (d[..., 2] < 0).numpy() & (np.abs(foot[..., :2]) < 49).all(-1)
    assert inside.sum() > 500 and np.isinf(distances[~inside & (
        d[..., 2] >= 0).numpy()]).all()  # the sky
    assert np.allclose(distances[inside], exact[inside], rtol=1e-3,
                       atol=1e-3)
    semantic, _ = project_labels(elements, rig, [distances])
    assert ((semantic[0] != NO_CLASS).sum() ==
            sum((s != 0).sum() for s in seen))  # a flat ground hides none
