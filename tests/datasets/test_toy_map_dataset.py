import numpy as np

from projects.maprf.datasets import ToyMapDataset
from projects.maprf.structures import load_map_json


def test_splits_are_disjoint_deterministic_and_write_gt(tmp_path):
    train = ToyMapDataset(str(tmp_path), 'train', num_frames=8)
    val = ToyMapDataset(str(tmp_path), 'val', num_frames=8)
    again = ToyMapDataset(str(tmp_path), 'train', num_frames=8)
    assert not np.allclose(train[0]['inputs'], val[0]['inputs'])
    np.testing.assert_array_equal(train[3]['inputs'], again[3]['inputs'])
    sample = train[0]['data_samples']
    assert sample['token'] == 'toy_train_000/000'
    assert sample['labels3d'].points.shape == (3, 20, 3)
    assert sample['labels3d'].closed.tolist() == [False, True, False]
    gt = load_map_json(tmp_path / 'gt' / 'val.json')
    assert len(gt.samples) == 8 and gt.dims == 3
