"""Multi-view fitting on frames painted from known 3D lines: the support
cost, visibility, and a condition misplaced along its own rays (which the
frame's own view cannot see) moved back by the other views."""
import numpy as np
import pytest
import torch

from projects.maprf.label_generators import (InstanceViews, fit_offsets,
                                             support_costs)
from projects.maprf.label_generators.multi_view_fit import (offset_grid,
                                                            visible_points)

from test_ipm_labeler import CAM2EGO, K, _frame  # one camera, painted

PIXEL = 1 / K[0, 0]  # a label pixel's angle, radians

CENTRE = CAM2EGO[:3, 3]


def _line(start, end, count):
    t = np.linspace(0, 1, count)[:, None]
    return np.asarray(start, float) + t * np.subtract(end, start)


def _chamfer(a, b):
    d = np.linalg.norm(a[:, None] - b[None], axis=-1)
    return 0.5 * (d.min(0).mean() + d.min(1).mean())


ACROSS = _line([14, -4, 0.0], [14, 4, 0.0], 2000)  # across the road
TRUTH = _line([14, -4, 0.0], [14, 4, 0.0], 20)
# the same line 8 % nearer along the frame's own rays: the frame sees it
# where it sees the truth, about 1.1 m too near
ALONG_RAYS = CENTRE + 0.92 * (TRUTH - CENTRE)


@pytest.fixture(scope='module')
def views():
    frames = [_frame(f's/{i}', x, [(5, 0, ACROSS)])
              for i, x in enumerate((0.0, -10.0, 8.0))]
    return frames, InstanceViews.from_samples(frames)


def _rows(views, count=1):
    return views.rows(np.full(count, 5))


def test_the_views_hold_every_instance_and_camera_that_sees_it(views):
    frames, all_views = views
    assert all_views.instances.tolist() == [5]
    assert all_views.labels.tolist() == [0]
    assert (all_views.slots >= 0).all()  # every view's camera sees it
    assert all_views.rows(np.array([5, 7])).tolist() == [0, -1]
    # its distance map is 0 on its pixels, a pixel's distance elsewhere
    own = all_views.maps[all_views.slots[0, 0, 0]]
    mask = frames[0]['labels2d'][0]['instance'] == 5
    assert (own[torch.from_numpy(mask)] == 0).all()
    assert own[~torch.from_numpy(mask)].min() >= 0.9  # 3 x 3 mask: ~1 px


def test_the_truth_costs_nothing_and_the_misplaced_line_costs_elsewhere(
        views):
    _, all_views = views
    points = torch.from_numpy(np.stack([TRUTH, ALONG_RAYS]))
    rows = _rows(all_views, 2)
    visible = visible_points(points, rows, all_views)
    assert visible.all()
    cost = support_costs(points[:, None], rows, all_views, visible)[:, 0]
    assert cost[0] < 0.05
    # the own view cannot tell them apart, nor the one 10 m behind (its
    # rays cross the frame's at a small angle); the one 8 m ahead can
    errors = all_views.errors(points[1], 0)
    assert errors[0].max() <= 1.5 * PIXEL
    assert errors[1].median() < 2 * PIXEL
    assert errors[2].median() > 8 * PIXEL and cost[1] > 0.3


def test_a_point_outside_every_image_is_not_visible(views):
    _, all_views = views
    behind = torch.tensor([[[-15.0, 0.0, 0.0], [14.0, 0.0, 0.0],
                            [14.0, 40.0, 0.0]]], dtype=torch.float64)
    errors = all_views.errors(behind[0], 0)
    assert torch.isinf(errors[:, 0]).all() and torch.isinf(errors[:, 2]).all()
    assert torch.isfinite(errors[:, 1]).all()
    # a view that sees fewer than min_visible of the points does not count
    visible = visible_points(behind, _rows(all_views), all_views,
                             min_visible=0.5)
    assert not visible.any()


def test_the_other_views_move_a_condition_misplaced_along_its_rays(views):
    frames, all_views = views
    start = torch.from_numpy(ALONG_RAYS[None])
    before = _chamfer(ALONG_RAYS, TRUTH)
    assert before > 1.0
    offsets, cost, start_cost = fit_offsets(start, _rows(all_views),
                                            all_views)
    moved = ALONG_RAYS + offsets[0].numpy()
    # back at its depth (a rigid move keeps it 8 % short: Chamfer 0.2 m)
    assert abs(moved[:, 0].mean() - 14.0) < 0.25
    assert abs(moved[:, 2].mean()) < 0.1
    assert _chamfer(moved, TRUTH) < 0.3
    assert cost[0] < start_cost[0]
    # the frame alone: its view is as content with the misplaced line
    alone = InstanceViews.from_samples(frames[:1])
    offsets, _, _ = fit_offsets(start, _rows(alone), alone)
    assert _chamfer(ALONG_RAYS + offsets[0].numpy(), TRUTH) > 0.8


def test_anchors_pull_a_line_along_the_drive_the_views_cannot_place():
    """A line along the drive: every frame's camera centre lies (nearly)
    in one plane with it, so a move within that plane costs nothing in any
    view; the IPM points of its instance (here exact) place it."""
    along = _line([6, 2, 0.0], [30, 2, 0.0], 3000)
    frames = [_frame(f's/{i}', x, [(3, 0, along)])
              for i, x in enumerate((0.0, -5.0, 5.0))]
    all_views = InstanceViews.from_samples(frames)
    truth = _line([8, 2, 0.0], [24, 2, 0.0], 20)
    # moved within the plane through the camera centre and the line
    towards = np.array([0.0, 2.0, -1.5]) / 2.5
    wrong = truth - 0.8 * towards
    rows = all_views.rows(np.array([3]))
    free, _, _ = fit_offsets(torch.from_numpy(wrong[None]), rows, all_views)
    free = wrong + free[0].numpy()
    assert np.abs(free[:, 1:] - truth[:, 1:]).mean(0).max() > 0.4
    anchors = [torch.from_numpy(_line([6, 2, 0.0], [26, 2, 0.0], 200))]
    held, _, _ = fit_offsets(torch.from_numpy(wrong[None]), rows, all_views,
                             anchors=anchors, anchor_weight=1.0)
    # back on the line (a move along it, which no view sees, aside)
    held = wrong + held[0].numpy()
    np.testing.assert_allclose(held[:, 1:], truth[:, 1:], atol=0.1)


def test_offset_grid_is_symmetric_through_zero():
    grid = offset_grid(1.0, 0.5, 0.3, 0.3)
    assert grid.shape == (5 * 5 * 3, 3)
    assert (grid == 0).all(1).any()
    np.testing.assert_allclose(grid.max(0).values, [1.0, 1.0, 0.3])
    assert offset_grid(0.0, 0.5, 0.0, 0.3).shape == (1, 3)


def test_frames_of_other_rigs_are_refused():
    one = _frame('s/0', 0.0, [(5, 0, ACROSS)])
    two = dict(one, token='s/1', cams=one['cams'] * 2,
               labels2d=one['labels2d'] * 2)
    with pytest.raises(ValueError, match='s/0'):
        InstanceViews.from_samples([one, two])


def test_coverage_is_the_share_of_the_instances_pixels_an_element_covers(
        views):
    _, all_views = views
    dense = _line([14, -4, 0.0], [14, 4, 0.0], 200)
    assert all_views.coverage(dense[None], 0) > 0.97
    half = _line([14, 0, 0.0], [14, 4, 0.0], 100)
    assert 0.4 < all_views.coverage(half[None], 0) < 0.6
    # the other half as a second element: covered together
    other = _line([14, -4, 0.0], [14, 0, 0.0], 100)
    assert all_views.coverage(np.stack([half, other]), 0) > 0.97
    away = dense + [0.0, 0.0, 1.0]  # a metre up: other pixels
    assert all_views.coverage(away[None], 0) < 0.05
    behind = dense - [30.0, 0.0, 0.0]
    assert all_views.coverage(behind[None], 0) == 0.0


def test_a_point_takes_the_least_error_over_the_cameras_of_a_view():
    """Two views. In the first, two cameras see the instance: a 60 x 40
    one (focal 40, distance map 3 everywhere) and a narrower-imaged,
    wider-angled 30 x 20 one (focal 10, its map padded to 60 x 40 with
    inf, a distance of row + col / 100 at each pixel); in the second, one
    60 x 40 camera (map 2) does and the other does not. Each point's error
    is the least, over the cameras of a view that see it, of its pixel's
    distance over that camera's focal length, inf where none does."""
    maps = torch.full((3, 40, 60), np.inf)
    maps[0] = 3.0
    rows, cols = torch.meshgrid(torch.arange(20.0), torch.arange(30.0),
                                indexing='ij')
    maps[1, :20, :30] = rows + cols / 100
    maps[2] = 2.0

    def camera(focal, width, height):
        return [[focal, 0, width / 2], [0, focal, height / 2], [0, 0, 1]]

    wide, narrow = camera(40.0, 60, 40), camera(10.0, 30, 20)
    views = InstanceViews(
        np.array([5]), np.array([0]), np.array([[[0, 1], [2, -1]]]), maps,
        torch.from_numpy(np.broadcast_to(CAM2EGO, (2, 2, 4, 4)).copy()),
        torch.tensor([[wide, narrow], [wide, wide]], dtype=torch.float64),
        torch.tensor([[[60, 40], [30, 20]], [[60, 40], [60, 40]]],
                     dtype=torch.float64),
        torch.tensor([[40.0, 10.0], [40.0, 40.0]], dtype=torch.float64))
    # ahead of the cameras: pixel (30, 20) of the wide ones, (15, 10) of
    # the narrow one; 45 degrees to the right: only the narrow one sees it,
    # at pixel (25, 10); behind: none
    points = torch.from_numpy(CENTRE + np.array(
        [[10.0, 0.0, 0.0], [10.0, -10.0, 0.0], [-10.0, 0.0, 0.0]]))
    errors = views.errors(points, 0)
    assert errors.shape == (2, 3)
    np.testing.assert_allclose(errors[0, :2].numpy(), [3 / 40, 10.25 / 10],
                               rtol=1e-6)
    assert errors[1, 0] == pytest.approx(2 / 40)
    assert torch.isinf(errors[0, 2]) and torch.isinf(errors[1, 1:]).all()
