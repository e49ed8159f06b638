"""The buffer test's shortcut never says 'intersect' where shapely says
no, on lines built to break it (hairpins, zigzags, short pieces)."""
import numpy as np
import shapely

from projects.maprf.evaluation.functional import (buffers_intersect,
                                                  chamfer_distance_pairs,
                                                  interior_points)
from projects.maprf.structures import resample_polylines

WIDTH = 2.0


def shape(rng, kind):
    if kind == 'walk':
        n = int(rng.integers(2, 25))
        return np.cumsum(rng.normal(size=(n, 2)) * rng.choice([0.3, 1, 3]),
                         0)
    if kind == 'hairpin':
        length, a = rng.uniform(0.5, 8), rng.uniform(0, 2 * np.pi)
        d = np.array([np.cos(a), np.sin(a)])
        n = np.array([-d[1], d[0]]) * rng.uniform(0, 0.5)
        b = rng.normal(size=2) * 2
        return np.array([b, b + d * length, b + d * length + n,
                         b + n + d * rng.uniform(-2, 2)])
    if kind == 'zigzag':
        n = int(rng.integers(3, 30))
        x = np.linspace(0, rng.uniform(1, 20), n)
        return np.stack([x, rng.choice([-1, 1], n) * rng.uniform(0, 2)], 1)
    p = rng.normal(size=2) * 3
    return np.stack([p, p + rng.normal(size=2) * rng.uniform(0, 3)])


def test_shortcut_agrees_with_shapely():
    rng = np.random.default_rng(0)
    kinds = ['walk', 'hairpin', 'zigzag', 'short']
    a = resample_polylines([shape(rng, kinds[i % 4]) for i in range(3000)],
                           100)
    b = resample_polylines([
        shape(rng, kinds[int(rng.integers(0, 4))]) + rng.normal(size=2) *
        rng.uniform(0, 4) for _ in range(3000)
    ], 100)
    index = np.arange(3000)
    _, closest = chamfer_distance_pairs(a, b, interior_points(a, WIDTH),
                                        interior_points(b, WIDTH))
    sure = closest <= WIDTH
    assert sure.sum() > 300  # the shortcut decides a good share
    truth = shapely.intersects(
        *(shapely.buffer(shapely.linestrings(x), WIDTH, cap_style='flat',
                         join_style='mitre') for x in (a, b)))
    assert not (sure & ~truth).any()
    np.testing.assert_array_equal(
        buffers_intersect(a, b, index, index, WIDTH, sure=sure), truth)
    np.testing.assert_array_equal(
        buffers_intersect(a, b, index, index, WIDTH), truth)
