"""match_split: a matcher that measures in the auxiliary frames gets them
as AuxiliaryViews (their rays in their own ego frames, the relative
poses), from the scene's one lookup and the round's ray settings; the
others get none."""
import numpy as np

from projects.maprf.matchers import BaseMatcher
from projects.maprf.self_training import RaySettings
from projects.maprf.self_training.stages import match_split
from projects.maprf.structures import (NO_CLASS, InstanceMatches, MapElements,
                                       MapPrediction)


class _Frames:
    """One scene of five frames 0.5 s apart, the ego 5 m further at each,
    one camera whose 2D labels show instance 3 (all frames alike)."""

    def __init__(self):
        semantic = np.full((4, 6), NO_CLASS, np.uint8)
        instance = np.zeros((4, 6), np.int32)
        semantic[2, 1:5], instance[2, 1:5] = 0, 3
        self.labels = [dict(semantic=semantic, instance=instance)]
        self.data_list = []
        for i in range(5):
            pose = np.eye(4)
            pose[0, 3] = 5.0 * i
            self.data_list.append(dict(
                token=f's/{i}', scene='s', frame_index=i, timestamp=0.5 * i,
                ego2global=pose, neighbours={}))

    def index_of(self, token):
        return int(token.split('/')[1])

    def __getitem__(self, index):
        cam = dict(K=np.array([[4.0, 0, 3], [0, 4.0, 2], [0, 0, 1]]),
                   cam2ego=np.eye(4))
        return dict(self.data_list[index], cams=[cam], labels2d=self.labels)


class _Recorder(BaseMatcher):
    def __init__(self, needs_views):
        self.needs_views = needs_views
        self.seen = {}

    def settings(self):
        return {}

    def match(self, prediction, rays, labels=None, views=None):
        self.seen[prediction.token] = views
        return InstanceMatches.empty(prediction.token, 0)


def _predictions(frames):
    return {info['token']: MapPrediction(info['token'], MapElements.empty())
            for info in frames.data_list}


def test_the_matcher_gets_the_auxiliary_views_it_needs():
    frames = _Frames()
    matcher = _Recorder(needs_views=True)
    match_split(matcher, frames, _predictions(frames), progress=False,
                aux_frames=RaySettings(aux_offsets=(-1.0, 1.0),
                                       min_baseline=0.0))
    assert matcher.seen['s/2'].tokens == ['s/0', 's/4']
    assert matcher.seen['s/0'].tokens == ['s/2']  # none 1 s before
    views = matcher.seen['s/2']
    # frame 2's ego origin is 10 m behind frame 4's and 10 m ahead of 0's
    np.testing.assert_allclose(views.ref2view[:, 0, 3], [10.0, -10.0])
    np.testing.assert_allclose(views.points_in(1, np.zeros(3)),
                               [-10.0, 0.0, 0.0])
    assert all(r.instances.tolist() == [3] * 4 for r in views.rays)
    # the default offsets (+-2 s) and baseline (4 m) when none are given
    match_split(matcher, frames, _predictions(frames), progress=False)
    assert matcher.seen['s/0'].tokens == ['s/4']


def test_a_matcher_without_views_gets_none():
    frames = _Frames()
    matcher = _Recorder(needs_views=False)
    match_split(matcher, frames, _predictions(frames), progress=False)
    assert set(matcher.seen) == {f's/{i}' for i in range(5)}
    assert all(v is None for v in matcher.seen.values())


class _ByToken(BaseMatcher):
    """Keeps prediction 0 with a cost that depends on the frame."""

    def settings(self):
        return {}

    def match(self, prediction, rays, labels=None, views=None):
        i = float(prediction.token.split('/')[1])
        return InstanceMatches(prediction.token, 1, [0], [3], [0], [1],
                               [i / 3], [0.5], [i / 3 - 0.5])


def test_forked_workers_match_what_one_process_matches():
    frames = _Frames()
    for info in frames.data_list[3:]:  # two scenes
        info['scene'] = 't'
    predictions = {info['token']: MapPrediction(
        info['token'], MapElements([0], np.zeros((1, 2, 3))))
        for info in frames.data_list}
    alone = match_split(_ByToken(), frames, predictions, progress=False)
    shared = match_split(_ByToken(), frames, predictions, progress=False,
                         workers=2)
    assert list(shared) == list(alone) == [f's/{i}' for i in range(5)]
    for token, matches in alone.items():
        assert shared[token].to_json() == matches.to_json()
