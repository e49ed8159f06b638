"""The ray sampler keeps exactly the samples within the radius of a neural
point of the ray's own frame, with their nearest neighbours."""
import torch

from projects.maprf.models.mc_nerf import sample_near_points


def brute_force(origins, directions, ray_frames, points, point_frames,
                near, far, step, radius, k):
    depths = torch.arange(near, far + 1e-6, step, dtype=torch.float64)
    kept = []
    for r in range(len(origins)):
        mine = torch.nonzero(point_frames == ray_frames[r])[:, 0]
        for t in depths:
            x = origins[r] + t * directions[r]
            gaps = (points[mine] - x).norm(dim=1)
            close = gaps <= radius
            if close.any():
                order = gaps[close].argsort()[:k]
                kept.append((r, round(float(t), 6),
                             set(mine[close][order].tolist())))
    return kept


def test_matches_brute_force():
    g = torch.Generator().manual_seed(0)
    points = torch.rand(30, 3, generator=g, dtype=torch.float64) * \
        torch.tensor([20.0, 10.0, 2.0], dtype=torch.float64) + \
        torch.tensor([2.0, -5.0, -1.0], dtype=torch.float64)
    point_frames = torch.repeat_interleave(torch.arange(2), 15)
    origins = torch.zeros(12, 3, dtype=torch.float64)
    directions = torch.randn(12, 3, generator=g, dtype=torch.float64)
    directions[:, 0] = directions[:, 0].abs() + 1.5
    directions /= directions.norm(dim=1, keepdim=True)
    ray_frames = torch.arange(12) % 2
    samples = sample_near_points(origins, directions, ray_frames, points,
                                 point_frames, 2, near=0.3, far=25.0,
                                 step=0.3, radius=1.5, num_neighbours=4)
    expected = brute_force(origins, directions, ray_frames, points,
                           point_frames, 0.3, 25.0, 0.3, 1.5, 4)
    got = [(int(r), round(float(t), 6),
            set(n for n in nb.tolist() if n >= 0))
           for r, t, nb in zip(samples.rays, samples.depths,
                               samples.neighbours)]
    assert len(expected) > 20  # the rays do pass near the points
    assert got == expected
    torch.testing.assert_close(
        samples.positions, origins[samples.rays] +
        samples.depths[:, None] * directions[samples.rays])


def test_rays_far_from_every_point_have_no_samples():
    points = torch.tensor([[10.0, 0.0, 0.0]])
    origins = torch.zeros(2, 3)
    directions = torch.tensor([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    samples = sample_near_points(origins, directions, torch.zeros(2).long(),
                                 points, torch.zeros(1).long(), 1,
                                 radius=1.0)
    assert set(samples.rays.tolist()) == {0}
    assert samples.depths.min() >= 9.0 - 1e-5 and \
        samples.depths.max() <= 11.0 + 1e-5
    # a point of another frame is not seen
    other = sample_near_points(origins, directions, torch.ones(2).long(),
                               points, torch.zeros(1).long(), 2)
    assert len(other) == 0
    empty = sample_near_points(origins[:0], directions[:0],
                               torch.zeros(0).long(), points,
                               torch.zeros(1).long(), 1)
    assert len(empty) == 0 and empty.num_rays == 0
