"""The log reader's ground surface: as a function and as a height field
for ray casting (fixture: tests/data/av2, a real Pittsburgh log)."""
import json
import os.path as osp
import shutil

import numpy as np
import pytest
import torch

pytest.importorskip('av2')

from projects.maprf.data_preparation.av2 import (  # noqa: E402
    read_ground_field, read_ground_height)

LOG = osp.join(osp.dirname(__file__), '..', '..', 'data', 'av2',
               '7fab2350-7eaf-3b7e-a39d-6937a4c1bede')


def test_the_field_is_the_function_on_the_raster():
    field, height = read_ground_field(LOG), read_ground_height(LOG)
    assert field.resolution == pytest.approx(0.3)
    xy = np.random.default_rng(0).uniform(field.origin.numpy(),
                                          field.upper.numpy(), (500, 2))
    z = field.sample(torch.from_numpy(xy)).numpy()
    assert np.abs(z - height(xy[:, 0], xy[:, 1])).max() < 1e-3
    assert np.ptp(z) > 1.0  # a real, hilly surface


def test_a_rotated_raster_is_refused(tmp_path):
    log = str(tmp_path / 'log')
    shutil.copytree(LOG, log)
    sim2 = next(f for f in (tmp_path / 'log' / 'map').iterdir()
                if f.name.endswith('Sim2_city.json'))
    spec = json.loads(sim2.read_text())
    spec['R'] = [0.0, -1.0, 1.0, 0.0]
    sim2.write_text(json.dumps(spec))
    with pytest.raises(ValueError, match='rotated'):
        read_ground_field(log)
