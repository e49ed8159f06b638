import math

import torch

from projects.maprf.geometry import intersect_rays_boxes, intersect_rays_plane

INF = float('inf')


def test_plane_hand_computed():
    origins = torch.tensor([[0.0, 0, 2], [0, 0, 2], [0, 0, 2], [1, 1, 1],
                            [0, 0, 2]])
    s = math.sqrt(0.5)
    directions = torch.tensor([[0.0, 0, -1], [s, 0, -s], [0, 0, 1],
                               [1, 0, 0], [0, 0, -1]])
    normal = torch.tensor([0.0, 0, 1])
    offset = torch.tensor([0.5, 0.5, 0.5, 0.5, 2.0])
    t, hit = intersect_rays_plane(origins, directions, normal, offset)
    assert hit.tolist() == [True, True, False, False, False]
    torch.testing.assert_close(
        t, torch.tensor([1.5, 1.5 / s, INF, INF, INF]))


def test_plane_tilted_and_broadcast():
    # plane x + z = 3 (normal not unit), rays (N,) against planes (P, 1)
    origins = torch.zeros(4, 3, dtype=torch.float64)
    directions = torch.eye(3, dtype=torch.float64)[[0, 1, 2, 0]]
    normal = torch.tensor([[1.0, 0, 1], [2.0, 0, 2]],
                          dtype=torch.float64)[:, None]
    offset = torch.tensor([[3.0], [6.0]], dtype=torch.float64)
    t, hit = intersect_rays_plane(origins, directions, normal, offset)
    assert t.shape == hit.shape == (2, 4) and t.dtype == torch.float64
    expected = torch.tensor([3.0, INF, 3.0, 3.0], dtype=torch.float64)
    torch.testing.assert_close(t, expected.expand(2, 4))


def test_boxes_hit_miss_and_nearest_of_two():
    boxes = torch.tensor([
        [10.0, 0, 1, 4, 2, 2, 0],  # x in [8, 12]
        [20.0, 0, 1, 2, 2, 2, 0],  # x in [19, 21]
        [0.0, 10, 1, 4, 2, 2, math.pi / 2],  # yawed: y in [8, 12]
    ])
    origins = torch.tensor([[0.0, 0, 1], [0, 0, 1], [15, 0, 1], [0, 0, 1],
                            [0, 0, 1], [10, 0, 1], [0, 0, 5]])
    s = math.sqrt(0.5)
    directions = torch.tensor([[1.0, 0, 0], [-1, 0, 0], [1, 0, 0],
                               [0, 1, 0], [s, s, 0], [1, 0, 0], [1, 0, 0]])
    t, index = intersect_rays_boxes(origins, directions, boxes)
    assert index.dtype == torch.int64
    assert index.tolist() == [0, -1, 1, 2, -1, 0, -1]
    torch.testing.assert_close(t, torch.tensor([8.0, INF, 4, 8, INF, 0,
                                                INF]))


def test_boxes_yaw_rotates_the_footprint():
    # a long thin box along the diagonal, hit sideways
    box = torch.tensor([[5.0, 5, 0, 10, 1, 1, math.pi / 4]])
    origins = torch.tensor([[5.0, 0, 0], [7.0, 0, 0], [9.5, 0, 0]])
    directions = torch.tensor([[0.0, 1, 0], [0, 1, 0], [0, 1, 0]])
    t, index = intersect_rays_boxes(origins, directions, box)
    # the box's long faces are the lines y = x +- 0.5 / cos(45 deg); its
    # corners reach x = 5 + 5.5 cos(45 deg) < 9.5
    half = 0.5 * math.sqrt(2)
    torch.testing.assert_close(t, torch.tensor([5 - half, 7 - half, INF]))
    assert index.tolist() == [0, 0, -1]


def test_boxes_none():
    t, index = intersect_rays_boxes(torch.zeros(3, 3), torch.eye(3),
                                    torch.zeros(0, 7))
    assert torch.isinf(t).all() and (index == -1).all()
