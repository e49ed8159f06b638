import math

import pytest
import torch

from projects.maprf.geometry import (HeightField, intersect_rays_height_field,
                                     intersect_rays_plane)


def grid_xy(field):
    """(H, W, 2) cell centres of a field."""
    rows, cols = field.heights.shape
    y, x = torch.meshgrid(
        torch.arange(rows, dtype=torch.float64) * field.resolution,
        torch.arange(cols, dtype=torch.float64) * field.resolution,
        indexing='ij')
    return torch.stack([x, y], -1) + field.origin


def field_of(fn, x_range, y_range, resolution, dtype=torch.float32):
    """A field sampling fn(x, y) at the cell centres of a rectangle."""
    origin = torch.tensor([x_range[0], y_range[0]], dtype=torch.float64)
    cols = round((x_range[1] - x_range[0]) / resolution) + 1
    rows = round((y_range[1] - y_range[0]) / resolution) + 1
    xy = torch.stack(
        torch.meshgrid(
            torch.arange(cols, dtype=torch.float64) * resolution,
            torch.arange(rows, dtype=torch.float64) * resolution,
            indexing='xy'), -1) + origin
    return HeightField(fn(xy[..., 0], xy[..., 1]).to(dtype), origin,
                       resolution)


def plane(x, y):
    return 0.3 + 0.08 * x - 0.05 * y


def gap(field, origins, directions, t):
    points = origins + t[:, None] * directions
    return points[:, 2] - field.sample(points[:, :2])


def brute_force_first_hit(field, origins, directions, t_max, spacing=0.005):
    """First sign change of f, sampled every ``spacing`` metres."""
    t = torch.arange(0, t_max, spacing, dtype=torch.float64)
    points = origins[:, None] + t[:, None] * directions[:, None]
    f = points[..., 2] - field.sample(points[..., :2]).double()
    below = (f <= 0) & ~torch.isnan(f)
    index = below.to(torch.uint8).argmax(1)
    return torch.where(below.any(1), t[index], float('inf'))


def camera_rays(height, pitches, yaws, dtype=torch.float32):
    """Rays from (0, 0, height), pitched down by ``pitches`` (radians)."""
    pitch, yaw = torch.meshgrid(pitches, yaws, indexing='ij')
    directions = torch.stack([
        torch.cos(pitch) * torch.cos(yaw),
        torch.cos(pitch) * torch.sin(yaw), -torch.sin(pitch)
    ], -1).reshape(-1, 3)
    origins = torch.tensor([0.0, 0.0, height]).expand_as(directions)
    return origins.to(dtype), directions.to(dtype)


def test_sample_is_exact_on_a_plane_and_nan_outside():
    field = field_of(plane, (-5, 5), (-3, 4), 0.5, torch.float64)
    assert field.heights.shape == (15, 21)
    torch.testing.assert_close(field.sample(grid_xy(field)), field.heights)
    xy = torch.rand(40, 3, 2, dtype=torch.float64) * torch.tensor(
        [10.0, 7.0], dtype=torch.float64) + torch.tensor(
            [-5.0, -3.0], dtype=torch.float64)
    torch.testing.assert_close(field.sample(xy), plane(xy[..., 0], xy[...,
                                                                      1]))
    outside = torch.tensor([[5.01, 0.0], [0.0, -3.01], [-6.0, 5.0],
                            [float('nan'), 0.0]], dtype=torch.float64)
    assert torch.isnan(field.sample(outside)).all()
    assert not field.contains(outside).any()
    corners = torch.tensor([[-5.0, -3.0], [5.0, 4.0]], dtype=torch.float64)
    assert field.contains(corners).all()
    torch.testing.assert_close(field.sample(corners),
                               plane(corners[:, 0], corners[:, 1]))


def test_sample_is_bilinear_between_cell_centres():
    heights = torch.tensor([[0.0, 1.0], [2.0, 5.0]])
    field = HeightField(heights, torch.tensor([10.0, 20.0]), 2.0)
    xy = torch.tensor([[11.0, 21.0], [12.0, 20.0], [10.0, 22.0],
                       [10.5, 20.0]])
    torch.testing.assert_close(field.sample(xy),
                               torch.tensor([2.0, 1.0, 2.0, 0.25]))


def test_sample_dtypes():
    field = field_of(plane, (-5, 5), (-3, 4), 0.5, torch.float32)
    xy = torch.zeros(3, 2, dtype=torch.float64)
    assert field.sample(xy).dtype == torch.float64
    assert field.sample(xy.float()).dtype == torch.float32
    assert field.normals(xy).dtype == torch.float64


def test_normals_of_a_plane_also_at_the_edge():
    field = field_of(plane, (-5, 5), (-3, 4), 0.5, torch.float64)
    expected = torch.tensor([-0.08, 0.05, 1.0], dtype=torch.float64)
    expected = expected / expected.norm()
    xy = torch.tensor([[0.1, 0.2], [-5.0, 4.0], [4.9, -2.95]],
                      dtype=torch.float64)
    torch.testing.assert_close(field.normals(xy), expected.expand(3, 3))
    assert torch.isnan(field.normals(torch.tensor([[6.0, 0.0]]))).all()


def test_invalid_fields_are_rejected():
    with pytest.raises(ValueError, match='finite'):
        HeightField(torch.tensor([[0.0, float('nan')], [0, 0]]),
                    torch.zeros(2), 1.0)
    with pytest.raises(ValueError, match='shape'):
        HeightField(torch.zeros(1, 5), torch.zeros(2), 1.0)


def test_flat_plane_matches_plane_intersection():
    field = field_of(lambda x, y: torch.full_like(x, 0.2), (-60, 60),
                     (-60, 60), 0.5)
    origins, directions = camera_rays(1.5, torch.linspace(0.03, 1.5, 30),
                                      torch.linspace(-math.pi, math.pi, 24))
    t, hit = intersect_rays_height_field(origins, directions, field, 150.0)
    t_ref, hit_ref = intersect_rays_plane(origins, directions,
                                          torch.tensor([0.0, 0, 1]),
                                          torch.tensor(0.2))
    # the plane hit beyond the raster is no hit of the field
    inside = field.contains((origins + t_ref[:, None] * directions)[:, :2])
    assert torch.equal(hit, hit_ref & inside)
    assert hit.sum() > 600
    torch.testing.assert_close(t[hit], t_ref[hit], atol=1e-3, rtol=1e-5)
    assert gap(field, origins[hit], directions[hit], t[hit]).abs().max() \
        < 0.01


def test_uphill_grade_at_grazing_angles_matches_the_plane():
    # an 8 % uphill road seen from 1.5 m, hit between 30 and 60 m: the ray
    # rises (or falls) slower than the road, a few degrees from grazing
    field = field_of(lambda x, y: 0.08 * x, (-10, 100), (-20, 20), 0.25)
    x_hit = torch.linspace(30.0, 60.0, 31)
    slope = 0.08 - 1.5 / x_hit
    lateral = torch.linspace(-0.2, 0.2, 5)
    directions = torch.stack([
        torch.ones(31, 5), lateral.expand(31, 5), slope[:, None].expand(31,
                                                                        5)
    ], -1).reshape(-1, 3)
    directions = directions / directions.norm(dim=-1, keepdim=True)
    origins = torch.tensor([0.0, 0, 1.5]).expand_as(directions)
    t, hit = intersect_rays_height_field(origins, directions, field, 150.0)
    t_ref, _ = intersect_rays_plane(origins, directions,
                                    torch.tensor([-0.08, 0, 1]),
                                    torch.tensor(0.0))
    assert hit.all()
    torch.testing.assert_close(t, t_ref, atol=0.01, rtol=0)
    assert gap(field, origins, directions, t).abs().max() < 0.01


def test_first_hit_is_the_narrow_bump_not_the_far_ground():
    # ground at 0 with a 1 m tall, 1.5 m wide ridge across x = 20 m; the
    # rays would meet the ground 25 to 55 m away (coarse step 0.9 m at 20 m)
    def ridge(x, y):
        return ((x - 20).abs() < 0.75).double()

    field = field_of(ridge, (-5, 80), (-10, 10), 0.1)
    origins, directions = camera_rays(
        1.5, torch.atan(1.5 / torch.tensor([25.0, 35.0, 45.0, 55.0])),
        torch.linspace(-0.3, 0.3, 7))
    t, hit = intersect_rays_height_field(origins, directions, field, 150.0)
    assert hit.all()
    x_hit = (origins + t[:, None] * directions)[:, 0]
    assert ((x_hit > 19.2) & (x_hit < 19.3)).all()
    t_ref = brute_force_first_hit(field, origins.double(),
                                  directions.double(), 25.0)
    torch.testing.assert_close(t.double(), t_ref, atol=0.01, rtol=0)


def test_smooth_hills_accuracy_and_first_crossing():
    def hills(x, y):
        return 0.8 * torch.sin(x / 6) * torch.cos(y / 5) + 0.02 * x

    field = field_of(hills, (-40, 40), (-40, 40), 0.2)
    origins, directions = camera_rays(1.5, torch.linspace(0.02, 1.0, 12),
                                      torch.linspace(-math.pi, math.pi, 9))
    t, hit = intersect_rays_height_field(origins, directions, field, 150.0)
    assert hit.sum() > 50
    assert gap(field, origins[hit], directions[hit], t[hit]).abs().max() \
        < 0.01
    t_ref = brute_force_first_hit(field, origins.double(),
                                  directions.double(), 60.0, 0.01)
    torch.testing.assert_close(t.double(), t_ref, atol=0.02, rtol=0)


def test_sky_rays_rays_leaving_the_raster_and_t_max_miss():
    field = field_of(lambda x, y: 0.1 * torch.sin(x), (-20, 20), (-20, 20),
                     0.25)
    origins = torch.tensor([
        [0.0, 0, 1.5],  # up into the sky
        [0.0, 0, 1.5],  # horizontal, above every height
        [18.0, 0, 1.5],  # outward and down: ground beyond the raster
        [30.0, 0, 1.5],  # outside the raster, pointing away
        [0.0, 0, -1.0],  # below the surface, downward
        [0.0, 0, 1.5],  # down, but hits at ~15 m > t_max
        [0.0, 0, 1.5],  # down: a hit
    ])
    directions = torch.tensor([[0.3, 0, 1], [1.0, 0, 0], [1, 0, -0.4],
                               [1.0, 0, -0.1], [0.0, 0, -1],
                               [1.0, 0, -0.1], [1.0, 0, -0.5]])
    directions = directions / directions.norm(dim=-1, keepdim=True)
    t_max = torch.tensor([150.0] * 5 + [10.0, 150.0])
    for i in range(len(origins)):
        t, hit = intersect_rays_height_field(origins[i:i + 1],
                                             directions[i:i + 1], field,
                                             t_max[i])
        assert hit.item() == (i == 6), i
        assert torch.isfinite(t).item() == (i == 6), i
    t, hit = intersect_rays_height_field(origins, directions, field, 150.0)
    assert hit.tolist() == [False] * 5 + [True, True]


def test_float64_keeps_float64_and_empty_input():
    field = field_of(plane, (-20, 20), (-20, 20), 0.5, torch.float32)
    origins, directions = camera_rays(1.5, torch.linspace(0.1, 1.0, 4),
                                      torch.zeros(1), torch.float64)
    t, hit = intersect_rays_height_field(origins, directions, field, 50.0)
    assert t.dtype == torch.float64 and hit.dtype == torch.bool
    assert hit.all()
    t, hit = intersect_rays_height_field(origins[:0], directions[:0], field,
                                         50.0)
    assert t.shape == hit.shape == (0, )
