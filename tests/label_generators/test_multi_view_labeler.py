"""MultiViewLabeler on a painted scene of three frames, its previous label
set the scene's flat-IPM labels: a prediction misplaced along its own rays
is moved back by the auxiliary frames, an instance no prediction explains
keeps its previous elements, and the options."""
import numpy as np
import pytest
from test_multi_view_fit import ACROSS, ALONG_RAYS, _frame, _line

from projects.maprf.datasets import SceneFrames
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.structures import (InstanceMatches, MapElements,
                                       MapPrediction)

ALONG = _line([6, -3, 0.0], [28, -3, 0.0], 3000)  # along the drive
XS = (0.0, -10.0, 8.0)


class _Scene:
    """Three painted frames of scene 's' (the dataset interface that
    :class:`SceneFrames` reads)."""

    data_meta = dict(ego_height=0.0)

    def __init__(self, lines=((5, 0, ACROSS), (6, 2, ALONG))):
        self.frames = [_frame(f's/{i}', x, lines) for i, x in enumerate(XS)]
        self.data_list = [
            dict(token=f['token'], scene='s', frame_index=i,
                 timestamp=float(i), ego2global=f['ego2global'].tolist(),
                 neighbours={'-2.0': 's/1', '2.0': 's/2'} if i == 0 else {})
            for i, f in enumerate(self.frames)]

    def index_of(self, token):
        return int(token.split('/')[1])

    def __getitem__(self, index):
        return self.frames[index]


def _ipm(scene=None, ground_height=0.0):
    """token -> the scene's flat-IPM labels (with instance ids)."""
    labeler = LABEL_GENERATORS.build(dict(
        type='IPMLabeler', mode='flat', ground_height=ground_height))
    scene = scene or _Scene()
    return labeler.label_scene(SceneFrames(scene, 's', [0, 1, 2]))


def _labeler(previous=None, **kwargs):
    prediction = MapPrediction('s/0', MapElements(
        [0], ALONG_RAYS[None], [0.9]))
    matches = InstanceMatches('s/0', 1, [0], [5], [5], [0], [0.1], [0.1],
                              [0.0])
    others = {f's/{i}': MapPrediction(f's/{i}', MapElements.empty(20, 3))
              for i in (1, 2)}
    empty = {f's/{i}': InstanceMatches.empty(f's/{i}', 0) for i in (1, 2)}
    return LABEL_GENERATORS.build(
        dict(type='MultiViewLabeler', **kwargs),
        default_args=dict(predictions={'s/0': prediction, **others},
                          matches={'s/0': matches, **empty},
                          previous=_ipm() if previous is None else previous,
                          provenance=dict(round=1)))


def _labels(labeler):
    return labeler.label_scene(SceneFrames(_Scene(), 's', [0, 1, 2]))


def test_a_misplaced_prediction_is_moved_back_by_the_auxiliary_frames():
    labeler = _labeler(anchor_weight=0.0, compare_previous=False)
    assert not labeler.needs_nerf and labeler.needs_previous
    assert labeler.settings()['generator'] == 'MultiViewLabeler'
    assert labeler.settings()['round'] == 1
    labels = _labels(labeler)['s/0']
    moved = labels.points[labels.labels == 0]
    assert len(moved) == 1
    assert ALONG_RAYS[:, 0].mean() < 13.0  # the prediction: 1.1 m near
    assert abs(moved[0][:, 0].mean() - 14.0) < 0.25
    assert abs(moved[0][:, 2].mean()) < 0.1
    # the along-the-drive boundary no prediction explains: its previous
    # (IPM) labels; every label says which instance it labels
    backup = labels.points[labels.labels == 2]
    assert len(backup) == 1
    np.testing.assert_allclose(backup[0][:, 1], -3.0, atol=0.2)
    assert labels.instances[labels.labels == 0].tolist() == [5]
    assert labels.instances[labels.labels == 2].tolist() == [6]
    stats = labeler.stats
    assert stats['frames'] == 3 and stats['moved'] == 1
    # frame 0's boundary, and both instances of the other frames
    assert stats['fallback'] == 5 and stats['instances'] == 6
    assert stats['cost_after'] < stats['cost_before']


def test_nothing_the_previous_set_had_is_lost():
    """Previous elements no kept prediction explains stay, whatever their
    instance (one no view sees, none at all); a frame without elements
    (which can record no ids) is no error."""
    previous = _ipm()
    far = np.stack([np.linspace(5, 25, 20), np.full(20, 12.0),
                    np.zeros(20)], 1)
    previous['s/0'] = MapElements.concatenate([previous['s/0'], MapElements(
        [0, 2], np.stack([far, far + [0, 1, 0]]), instances=[99, 0])], 20)
    previous['s/1'] = MapElements.empty(20, 3)
    labels = _labels(_labeler(previous, compare_previous=False))
    assert sorted(labels['s/0'].instances.tolist()) == [0, 5, 6, 99]
    assert len(labels['s/1']) == 0
    dropped = _labels(_labeler(previous, compare_previous=False,
                               fallback='drop'))
    assert dropped['s/0'].instances.tolist() == [5]


def test_the_views_auxiliary_frames_at_time_offsets():
    """Frame 0's views at +1 s and +2 s (frames 1 and 2: 10 m behind,
    8 m ahead) correct the prediction, +2 s alone in part, the frame alone
    not at all."""
    def moved(offsets):
        labels = _labels(_labeler(anchor_weight=0.0, aux_offsets=offsets,
                                  compare_previous=False))
        line = labels['s/0'].points[labels['s/0'].labels == 0][0]
        return line[:, 0].mean()

    assert abs(moved([1.0, 2.0]) - 14.0) < 0.25
    assert moved([]) < 13.1 < moved([2.0])
    assert _labeler(aux_offsets=(2, )).settings()['aux_offsets'] == [2.0]


def test_the_fallback_and_the_cost_gate():
    dropped = _labels(_labeler(fallback='drop', compare_previous=False))
    assert dropped['s/0'].labels.tolist() == [0]
    assert len(dropped['s/1']) == 0
    # a gate no element passes: the crossing line's instance falls back
    gated = _labeler(max_cost=0.0, compare_previous=False)
    labels = _labels(gated)['s/0']
    assert sorted(labels.labels.tolist()) == [0, 2]
    assert gated.stats['replaced'] == 1
    line = labels.points[labels.labels == 0][0]
    np.testing.assert_allclose(line[:, 0], 14.0, atol=0.3)  # flat IPM


def test_an_instance_keeps_the_better_supported_of_moved_and_previous():
    """The views alone leave the moved line a little off; the previous
    labels (flat IPM of this flat ground) are exact, and label the instance
    better: they are kept. Previous labels from a ground 0.5 m too high
    (every line too near) label it worse: the moved line is kept."""
    exact = _labeler(anchor_weight=0.0, fallback='drop',
                     compare_previous=True)
    labels = _labels(exact)['s/0']
    assert exact.stats['previous_better'] == 1
    line = labels.points[labels.labels == 0][0]
    np.testing.assert_allclose(line[:, 0], 14.0, atol=0.15)
    high = _labeler(_ipm(ground_height=0.5), anchor_weight=0.0,
                    fallback='drop', compare_previous=True)
    labels = _labels(high)['s/0']
    assert high.stats['previous_better'] == 0
    assert abs(labels.points[labels.labels == 0][0][:, 0].mean() - 14) < 0.25


def test_the_previous_labels_anchor_the_move():
    """Anchored to previous labels 0.5 m too near (a ground too high),
    the moved line lands nearer than the views alone put it."""
    def moved(weight):
        labels = _labels(_labeler(_ipm(ground_height=0.5),
                                  anchor_weight=weight,
                                  compare_previous=False))['s/0']
        return labels.points[labels.labels == 0][0][:, 0].mean()

    assert moved(5.0) < moved(0.0) - 0.2


def test_the_pieces_of_an_instance_no_prediction_covers_are_kept():
    """A boundary seen in two pieces (one instance id), only the near
    one predicted: with ``fill_gaps`` its far piece comes from the previous
    labels, without it the instance has the predicted piece only."""
    near, far = _line([6, 3, 0.0], [12, 3, 0.0], 1000), _line(
        [24, 3, 0.0], [29, 3, 0.0], 1000)  # beyond split_curves' 10 m gap
    scene = _Scene([(7, 2, np.concatenate([near, far]))])
    predicted = _line([6, 3, 0.0], [12, 3, 0.0], 20)

    def labels(**kwargs):
        labeler = LABEL_GENERATORS.build(
            dict(type='MultiViewLabeler', compare_previous=False, **kwargs),
            default_args=dict(
                predictions={'s/0': MapPrediction('s/0', MapElements(
                    [2], predicted[None], [0.9]))},
                matches={'s/0': InstanceMatches('s/0', 1, [0], [7], [7],
                                                [0], [0.1], [0.1], [0.0])}))
        views = scene.frames
        matches = labeler.matches['s/0']
        out = labeler.label_frame(views, matches.select(
            labeler.predictions['s/0']), matches, _ipm(scene)['s/0'])
        return out, labeler.stats

    filled, stats = labels(fill_gaps=2.0)
    assert stats['gaps'] == 1 and len(filled) == 2
    starts = sorted(filled.points[:, :, 0].min(1).round())
    assert starts[0] <= 7 and 23 <= starts[1] <= 25
    alone, stats = labels()
    assert stats['gaps'] == 0 and len(alone) == 1


def test_bad_settings_and_missing_inputs_are_refused():
    with pytest.raises(ValueError, match='fallback'):
        _labeler(fallback='nerf')
    with pytest.raises(ValueError, match='xy_rang'):
        _labeler(search=dict(xy_rang=1.0))
    labeler = LABEL_GENERATORS.build(dict(type='MultiViewLabeler'))
    with pytest.raises(ValueError, match='s/0: no predictions'):
        _labels(labeler)
    with pytest.raises(ValueError, match='s/1: not in the previous'):
        _labels(_labeler({'s/0': _ipm()['s/0']}))
    # a previous set made before instance ids were recorded
    bare = {t: MapElements(e.labels, e.points) for t, e in _ipm().items()}
    with pytest.raises(ValueError, match='s/0: .*records no instance ids'):
        _labels(_labeler(bare))


def test_only_instances_the_previous_set_labels_are_labelled():
    """A prediction of an instance the previous set has no element of in
    the frame is left out, unless ``new_instances``."""
    previous = _ipm()
    previous['s/0'] = previous['s/0'][previous['s/0'].instances != 5]
    labeler = _labeler(previous, compare_previous=False)
    labels = _labels(labeler)['s/0']
    assert labels.instances.tolist() == [6]
    assert labeler.stats['unlabelled'] == 1 and labeler.stats['moved'] == 0
    labels = _labels(_labeler(previous, compare_previous=False,
                              new_instances=True))['s/0']
    assert sorted(labels.instances.tolist()) == [5, 6]
