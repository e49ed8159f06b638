import math

import torch

from projects.maprf.geometry import (make_transform, pixel_rays,
                                     project_points, rays_from_pixels,
                                     rotation_from_euler, scale_intrinsics)

#: Camera axes in the ego frame for a forward camera: x right = -y_ego,
#: y down = -z_ego, z forward = x_ego (columns).
FORWARD = torch.tensor([[0.0, 0, 1], [-1, 0, 0], [0, -1, 0]],
                       dtype=torch.float64)


def cameras(dtype=torch.float64):
    """Three cameras: K (3, 3, 3), cam2ego (3, 4, 4)."""
    K = torch.tensor([[[100.0, 0, 4], [0, 100, 3], [0, 0, 1]],
                      [[80.0, 0.5, 5.5], [0, 90, 2.5], [0, 0, 1]],
                      [[120.0, 0, 3], [0, 110, 4], [0, 0, 1]]],
                     dtype=dtype)
    yaw = torch.tensor([0.0, math.pi / 3, -2.0], dtype=torch.float64)
    pitch = torch.tensor([0.0, 0.1, -0.05], dtype=torch.float64)
    roll = torch.tensor([0.0, 0.02, 0.0], dtype=torch.float64)
    rotation = rotation_from_euler(yaw, pitch, roll) @ FORWARD
    translation = torch.tensor([[1.5, 0, 1.6], [1.0, 0.5, 1.5],
                                [-1.0, -0.4, 1.7]], dtype=torch.float64)
    return K, make_transform(rotation, translation).to(dtype)


def test_project_rays_at_known_depth_returns_pixels():
    K, cam2ego = cameras()
    uv = torch.rand(3, 50, 2, dtype=torch.float64) * torch.tensor(
        [9.0, 7.0], dtype=torch.float64) - 0.5
    origins, dirs = rays_from_pixels(uv, K, cam2ego)
    torch.testing.assert_close(torch.linalg.vector_norm(dirs, dim=-1),
                               torch.ones(3, 50, dtype=torch.float64))
    depth = torch.rand(3, 50, dtype=torch.float64) * 50 + 1
    optical_axis = cam2ego[:, None, :3, 2]
    distance = depth / (dirs * optical_axis).sum(-1)
    points = origins + distance[..., None] * dirs
    uv_back, depth_back = project_points(points, K, cam2ego)
    torch.testing.assert_close(uv_back, uv)
    torch.testing.assert_close(depth_back, depth)


def test_project_points_broadcasts_shared_points():
    K, cam2ego = cameras()
    points = torch.tensor([[[10.0, 1.0, 0.0], [5.0, -2.0, 1.0]]],
                          dtype=torch.float64)
    uv, depth = project_points(points, K, cam2ego)
    assert uv.shape == (3, 2, 2) and depth.shape == (3, 2)
    uv1, depth1 = project_points(points[0], K[1], cam2ego[1])
    torch.testing.assert_close(uv[1], uv1)
    torch.testing.assert_close(depth[1], depth1)


def test_project_points_forward_camera_by_hand():
    K, cam2ego = cameras()
    # 10 m ahead of camera 0 (at x = 1.5, z = 1.6), 1 m left, 0.5 m up
    uv, depth = project_points(
        torch.tensor([[11.5, 1.0, 2.1]], dtype=torch.float64), K[0],
        cam2ego[0])
    torch.testing.assert_close(depth, torch.tensor([10.0],
                                                   dtype=torch.float64))
    torch.testing.assert_close(
        uv, torch.tensor([[4 - 10.0, 3 - 5.0]], dtype=torch.float64))


def test_points_behind_camera_have_finite_uv_and_negative_depth():
    K, cam2ego = cameras()
    uv, depth = project_points(
        torch.tensor([[-10.0, 0.0, 1.6], [1.5, 0.0, 1.6]],
                     dtype=torch.float64), K[0], cam2ego[0])
    assert depth[0] < 0 and depth[1] == 0
    assert torch.isfinite(uv).all()


def test_pixel_rays_principal_point_is_optical_axis():
    K, cam2ego = cameras()
    origins, dirs = pixel_rays(K[0], cam2ego[0], 7, 9)
    assert origins.shape == dirs.shape == (7, 9, 3)
    torch.testing.assert_close(dirs[3, 4], cam2ego[0, :3, 2])
    torch.testing.assert_close(origins, cam2ego[0, :3, 3].expand(7, 9, 3))
    forward = torch.tensor([1.0, 0, 0], dtype=torch.float64)
    torch.testing.assert_close(dirs[3, 4], forward)
    # column u grows to the right (-y), row v downward (-z)
    assert dirs[3, 8, 1] < 0 and dirs[6, 4, 2] < 0


def test_pixel_rays_batch_and_pixel_order():
    K, cam2ego = cameras()
    origins, dirs = pixel_rays(K, cam2ego, 7, 9)
    assert origins.shape == dirs.shape == (3, 7, 9, 3)
    uv, _ = project_points(origins + 5 * dirs, K[:, None], cam2ego[:, None])
    v, u = torch.meshgrid(torch.arange(7.0, dtype=torch.float64),
                          torch.arange(9.0, dtype=torch.float64),
                          indexing='ij')
    torch.testing.assert_close(uv, torch.stack([u, v], -1).expand(
        3, 7, 9, 2))


def test_scale_intrinsics_keeps_projections_consistent():
    K, cam2ego = cameras()
    points = torch.tensor([[[8.0, 0.5, 1.0], [20.0, -3.0, 0.0],
                            [3.0, 2.0, 2.0]]], dtype=torch.float64)
    uv, _ = project_points(points, K, cam2ego)
    for sx, sy in ((0.5, 0.5), (2.0, 1.5), (0.25, 0.4)):
        scaled = scale_intrinsics(K, sx, sy)
        uv_scaled, _ = project_points(points, scaled, cam2ego)
        scale = torch.tensor([sx, sy], dtype=torch.float64)
        torch.testing.assert_close(uv_scaled, scale * (uv + 0.5) - 0.5)
    per_camera = scale_intrinsics(K, torch.tensor([0.5, 1.0, 2.0]), 1.0)
    torch.testing.assert_close(per_camera[1], K[1])
    torch.testing.assert_close(per_camera[2, 0, 2], 2 * (K[2, 0, 2] + 0.5) -
                               0.5)


def test_dtypes_preserved():
    for dtype in (torch.float32, torch.float64):
        K, cam2ego = cameras(dtype)
        origins, dirs = pixel_rays(K, cam2ego, 2, 3)
        uv, depth = project_points(origins + dirs, K[:, None],
                                   cam2ego[:, None])
        assert {t.dtype for t in (origins, dirs, uv, depth)} == {dtype}
        assert scale_intrinsics(K, 0.5, 0.5).dtype == dtype
