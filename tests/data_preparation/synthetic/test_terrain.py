import numpy as np
import pytest

from projects.maprf.data_preparation.synthetic.terrain import random_terrain


def test_hilly_terrain_is_drivable_and_not_flat():
    x, y = np.meshgrid(np.linspace(-80, 80, 161), np.linspace(-80, 80, 161))
    curvatures = []
    for seed in range(10):
        terrain = random_terrain(np.random.default_rng(seed), 'hilly')
        z = terrain(x, y)
        gy, gx = np.gradient(z, 1.0)
        assert np.hypot(gx, gy).max() < 0.095  # slopes of a road
        curvatures.append(np.abs(np.gradient(gx, 1.0, axis=1)).max())
    assert np.median(curvatures) > 2e-3  # crests and sags


def test_flat_and_mixed():
    flat = random_terrain(np.random.default_rng(0), 'flat')
    assert flat(np.array([3.0]), np.array([-7.0]))[0] == 0.0
    kinds = {random_terrain(np.random.default_rng(s), 'mixed').kind
             for s in range(20)}
    assert kinds == {'hilly', 'flat'}
    with pytest.raises(ValueError, match='terrain'):
        random_terrain(np.random.default_rng(0), 'mountains')
