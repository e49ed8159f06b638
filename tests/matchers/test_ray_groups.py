"""Point-to-half-ray distances: the L1 distance to the point's projection
onto the part of each ray in front of its camera."""
import numpy as np

from projects.maprf.matchers import (paired_point_ray_distances,
                                     point_ray_distances)


def _reference(point, origin, direction):
    along = max(float(np.dot(point - origin, direction)), 0.0)
    return np.abs(point - origin - along * direction).sum()


def test_distances_are_each_pairs_l1_distance_to_the_half_ray():
    rng = np.random.default_rng(0)
    points = rng.normal(size=(4, 5, 3)) * 10
    origins = rng.normal(size=(3, 6, 3))
    directions = rng.normal(size=(3, 6, 3))
    directions /= np.linalg.norm(directions, axis=-1, keepdims=True)
    dist = point_ray_distances(points, origins, directions)
    assert dist.shape == (4, 3, 6, 5)
    for n, g, r, p in np.ndindex(*dist.shape):
        assert np.isclose(dist[n, g, r, p], _reference(
            points[n, p], origins[g, r], directions[g, r]), rtol=1e-12)
    paired = paired_point_ray_distances(points[:3], origins, directions)
    np.testing.assert_array_equal(
        paired, dist[np.arange(3), np.arange(3)])


def test_a_point_behind_the_camera_is_compared_with_its_centre():
    dist = point_ray_distances(np.array([[[-2.0, 1.0, 0.0]]]),
                               np.zeros((1, 1, 3)),
                               np.array([[[1.0, 0.0, 0.0]]]))
    assert dist[0, 0, 0, 0] == 3.0
