"""AuxiliaryViews: each auxiliary frame's rays in its own ego frame, and
the relative pose that carries the reference frame's points into it."""
import numpy as np
import pytest

from projects.maprf.structures import NO_CLASS, AuxiliaryViews, LabelledRays


def _sample(token, pose):
    semantic = np.full((4, 6), NO_CLASS, np.uint8)
    instance = np.zeros((4, 6), np.int32)
    semantic[2, 1:5], instance[2, 1:5] = 0, 3
    return dict(token=token, ego2global=pose,
                cams=[dict(K=np.array([[4.0, 0, 3], [0, 4.0, 2], [0, 0, 1]]),
                           cam2ego=np.eye(4))],
                labels2d=[dict(semantic=semantic, instance=instance)])


def test_views_from_samples_move_reference_points_into_each_view():
    turn = np.eye(4)
    turn[:3, :3] = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]  # yaw 90 degrees
    turn[:3, 3] = [10.0, 5.0, 0.0]
    ahead = np.eye(4)
    ahead[0, 3] = 4.0
    reference = _sample('s/0', ahead)
    views = AuxiliaryViews.from_samples(reference, [_sample('s/1', turn)])
    assert len(views) == 1 and views.tokens == ['s/1']
    # the view's rays stay in its own ego frame
    own = LabelledRays.from_sample(_sample('s/1', turn))
    np.testing.assert_allclose(views.rays[0].directions, own.directions)
    assert views.rays[0].instances.tolist() == [3] * 4
    # reference ego (0, 0, 0) is world (4, 0, 0): 5 m behind the turned
    # view's ego and 6 m to its left
    points = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 2.0]]])
    np.testing.assert_allclose(views.points_in(0, points),
                               [[[-5.0, 6.0, 0.0], [-5.0, 5.0, 2.0]]],
                               atol=1e-12)
    assert len(AuxiliaryViews.empty()) == 0


def test_views_refuse_mismatched_lengths():
    with pytest.raises(ValueError, match='2 poses'):
        AuxiliaryViews([LabelledRays.empty()], np.zeros((2, 4, 4)), ['a'])
