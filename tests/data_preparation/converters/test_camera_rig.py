"""Camera rigs: the built-in calibrations, scaled intrinsics, bad rig
files."""
import json

import numpy as np
import pytest
import torch

from projects.maprf.data_preparation.converters import load_rig
from projects.maprf.geometry import project_points


def test_builtin_rigs():
    nus = load_rig('nuscenes', 0.07)
    assert len(nus) == 6 and nus.sizes[0].tolist() == [112, 63]
    av2 = load_rig('av2', 0.05)
    assert len(av2) == 7
    assert av2.names[0] == 'ring_front_center'
    assert av2.sizes[0, 1] > av2.sizes[0, 0]  # portrait


def test_scaled_intrinsics_project_consistently():
    full, small = load_rig('nuscenes', 1.0), load_rig('nuscenes', 0.1)
    point = torch.tensor([[[12.0, 1.5, 0.3]]], dtype=torch.float64)
    uv_full, _ = project_points(point, torch.from_numpy(full.K[:1]),
                                torch.from_numpy(full.cam2ego[:1]))
    uv_small, _ = project_points(point, torch.from_numpy(small.K[:1]),
                                 torch.from_numpy(small.cam2ego[:1]))
    ratio = small.sizes[0] / full.sizes[0]
    np.testing.assert_allclose(uv_small[0, 0].numpy(),
                               ratio * (uv_full[0, 0].numpy() + 0.5) - 0.5,
                               atol=1e-9)


def test_rig_file_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match='camera rig'):
        load_rig('kitti', 0.1)
    bad = tmp_path / 'rig.json'
    bad.write_text(json.dumps(dict(cameras=[dict(name='a')])))
    with pytest.raises(ValueError, match='not a camera rig'):
        load_rig(str(bad), 0.1)
    bad.write_text('{"cameras": [')
    with pytest.raises(ValueError, match='camera rig.*truncated') as info:
        load_rig(str(bad), 0.1)
    assert str(bad) in str(info.value)
