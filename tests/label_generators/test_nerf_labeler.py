"""NeRFLabeler on a constructed frame: the max-density points of each
instance's rays become its label (grouped, fitted, clipped); instances
without density go to the fallback. The field is an oracle standing in
for a trained MC-NeRF: its density lies on the conditions it is given (the
labeler's kept predictions of the frame), raised by the 0.3 m they are too
low, so the labels follow the conditions the labeler passes: the test
checks the labeler, not a field."""
import numpy as np
import pytest
import torch

from projects.maprf.datasets import SceneFrames
from projects.maprf.geometry import project_points
from projects.maprf.label_generators import NeRFLabeler
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.structures import (NO_CLASS, InstanceMatches, MapElements,
                                       MapPrediction, RayRenderings,
                                       resample_polylines)

K = np.array([[60.0, 0.0, 48.0], [0.0, 60.0, 36.0], [0.0, 0.0, 1.0]])
CAM2EGO = np.eye(4)
CAM2EGO[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # looking along +x
CAM2EGO[:3, 3] = [0.0, 0.0, 1.5]
ELEMENTS = {3: (0, np.array([[6.0, -2.0, 0.4], [40.0, -2.0, 0.4]])),
            5: (2, np.array([[6.0, 3.0, 0.2], [20.0, 3.0, 0.2]]))}


def frame():
    """One camera whose 2D labels are the elements' projections."""
    semantic = np.full((72, 96), NO_CLASS, np.uint8)
    instance = np.zeros((72, 96), np.int32)
    for inst, (label, line) in ELEMENTS.items():
        dense = resample_polylines([line], 4000)[0]
        uv, depth = project_points(torch.from_numpy(dense),
                                   torch.from_numpy(K),
                                   torch.from_numpy(CAM2EGO))
        uv = np.round(uv.numpy()).astype(int)
        ok = ((depth.numpy() > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < 96)
              & (uv[:, 1] >= 0) & (uv[:, 1] < 72))
        semantic[uv[ok, 1], uv[ok, 0]] = label
        instance[uv[ok, 1], uv[ok, 0]] = inst
    return dict(token='s/000', scene='s', frame_index=0, timestamp=0.0,
                ego2global=np.eye(4), neighbours={},
                cams=[dict(name='front', K=K, cam2ego=CAM2EGO)],
                labels2d=[dict(semantic=semantic, instance=instance)])


class OneFrame:
    """The frame as a dataset (what SceneFrames walks through)."""

    data_root = '.'
    data_meta = {}

    def __init__(self):
        self.sample = frame()
        self.data_list = [dict(self.sample)]

    def __getitem__(self, index):
        return self.sample

    def index_of(self, token):
        return 0


LIFT = 0.3  # the predictions below are this much too low


class NeuralPointsStub:
    """The neural points of a frame's conditions: dense points along each
    condition and, per point, the condition it comes from (``elements``,
    what the labeler reads of them)."""

    def __init__(self, positions, elements):
        self.positions = positions
        self.elements = elements


class OracleField:
    """Density 10 /m at each ray's nearest approach to the conditions it
    is given, each raised by ``LIFT`` (conditions of the ``missing``
    classes get none: a field that learned nothing there), none
    elsewhere."""

    device = torch.device('cpu')

    def __init__(self, missing=()):
        self.missing = missing

    def neural_points(self, predictions):
        assert len(predictions) == 1  # one frame at a time
        assert all(p.instance_features is not None for p in predictions)
        elements = predictions[0].elements
        rows = [i for i, label in enumerate(elements.labels)
                if label not in self.missing]
        lines = [resample_polylines([elements.points[i] + [0, 0, LIFT]],
                                    2000)[0] for i in rows]
        return NeuralPointsStub(
            np.concatenate(lines) if lines else np.zeros((0, 3)),
            torch.as_tensor(np.repeat(rows, 2000), dtype=torch.long))

    def densest(self, origins, directions, points, groups=None,
                point_groups=None):
        """Density and depth at each ray's nearest approach to the points
        (to those of its group, where it has one)."""
        o, d = origins.double().numpy(), directions.double().numpy()
        if not len(points.positions):
            return torch.zeros(len(o)), torch.zeros(len(o))
        rel = points.positions[None] - o[:, None]
        along = (rel * d[:, None]).sum(-1)
        gap = np.linalg.norm(rel - along[..., None] * d[:, None], axis=-1)
        if groups is not None:
            groups = np.asarray(groups)[:, None]
            gap = np.where((groups < 0) | (point_groups[None] == groups),
                           gap, np.inf)
        best = gap.argmin(1)
        rows = np.arange(len(o))
        depth = torch.as_tensor(along[rows, best], dtype=torch.float32)
        density = torch.as_tensor(np.where(gap[rows, best] < 0.3, 10.0, 0.0),
                                  dtype=torch.float32)
        return density, depth

    def densest_in_groups(self, origins, directions, frames, points,
                          ray_groups, point_groups):
        self.grouped = ray_groups.numpy()
        # each condition's 2D instance, as the labeler assigned it
        self.owners = {int(e): int(g) for e, g in zip(points.elements,
                                                      point_groups)}
        return self.densest(origins, directions, points, ray_groups.numpy(),
                            point_groups.numpy())

    def render_chunked(self, origins, directions, frames, points):
        density, depth = self.densest(origins, directions, points)
        zeros = torch.zeros(len(o := origins))
        return RayRenderings(torch.zeros(len(o), 3), torch.zeros(len(o), 8),
                             zeros, density, depth, depth,
                             torch.ones(len(o), dtype=torch.long))


def conditions(divider_depth=1.0, divider_shift=(0.0, 0.0, 0.0)):
    """A prediction of each element (too low by ``LIFT``), matched to its
    instance; the divider's moved along the camera's rays to
    ``divider_depth`` times its depth, then by ``divider_shift`` m."""
    camera = CAM2EGO[:3, 3]
    divider, boundary = (line for _, line in ELEMENTS.values())
    divider = camera + divider_depth * (divider - camera) + divider_shift
    points = resample_polylines([divider, boundary], 20) - [0, 0, LIFT]
    prediction = MapPrediction('s/000', MapElements(
        [0, 2], points, [0.9, 0.8]), np.ones((2, 4), np.float32))
    matches = InstanceMatches('s/000', 2, [0, 1], [3, 5], [3, 5], [0, 0],
                              [0.1, 0.2], [0.1, 0.1], [0.0, 0.1])
    return {'s/000': prediction}, {'s/000': matches}


def label(fallback='drop', missing=(), field=None, given=None, **kw):
    predictions, matches = given or conditions()
    labeler = LABEL_GENERATORS.build(
        dict(type='NeRFLabeler', fallback=fallback,
             ipm=dict(mode='flat') if fallback == 'ipm' else None, **kw),
        default_args=dict(nerf=field or OracleField(missing),
                          predictions=predictions, matches=matches))
    dataset = OneFrame()
    labels = labeler.label_scene(SceneFrames(dataset, 's', [0]))['s/000']
    return labeler, labels


def test_labels_lie_on_the_elements_and_are_clipped():
    labeler, labels = label()
    assert sorted(labels.labels.tolist()) == [0, 2]
    for element_label, points in zip(labels.labels, labels.points):
        line = ELEMENTS[3 if element_label == 0 else 5][1]
        # the fitting (shared with IPM) rounds off the ends a little
        assert np.median(np.abs(points[:, 2] - line[0, 2])) < 0.05
        assert np.abs(points[:, 2] - line[0, 2]).max() < 0.3
        assert np.median(np.abs(points[:, 1] - line[0, 1])) < 0.05
    assert labels.points[..., 0].max() <= 30.0 + 1e-9  # the range
    assert labeler.stats['instances'] == 2 and labeler.stats['empty'] == 0
    assert labeler.settings()['generator'] == 'NeRFLabeler'


def test_instances_without_density_and_the_fallbacks():
    # the field learned nothing on the boundary (class 2, instance 5)
    labeler, labels = label('drop', missing=(2, ))
    assert labels.labels.tolist() == [0]
    assert labeler.stats['empty'] == 1 and labeler.stats['fallback'] == 0
    labeler, labels = label('prediction', missing=(2, ))
    assert sorted(labels.labels.tolist()) == [0, 2]
    boundary = labels.points[labels.labels == 2][0]
    assert np.abs(boundary[:, 2] - (-0.1)).max() < 1e-9  # as predicted
    assert labeler.stats['fallback'] == 1
    labeler, labels = label('ipm', missing=(2, ))
    assert sorted(labels.labels.tolist()) == [0, 2]
    boundary = labels.points[labels.labels == 2][0]
    assert np.abs(boundary[:, 2]).max() < 1e-6  # flat IPM: on the ground


def test_instance_selection_asks_for_each_ray_s_own_element():
    # every ray is grouped by its 2D instance (both are matched); with
    # 'density' no group is asked for and the labels are the same here,
    # where no ray passes near the other element
    field = OracleField()
    _, labels = label(field=field)
    assert set(field.grouped.tolist()) == {3, 5}
    assert field.owners == {0: 3, 1: 5}  # the conditions' matched instances
    _, plain = label(select='density')
    np.testing.assert_allclose(np.sort(labels.points, axis=None),
                               np.sort(plain.points, axis=None))
    # an instance with no matched prediction: its rays take every sample
    predictions, matches = conditions()
    only = InstanceMatches('s/000', 2, [0, 1], [3, 0], [3, 0], [0, 0],
                           [0.1, 0.2], [0.1, 0.1], [0.0, 0.1])
    labeler = NeRFLabeler(nerf=field, predictions=predictions,
                          matches={'s/000': only})
    labeler.label_scene(SceneFrames(OneFrame(), 's', [0]))
    assert set(field.grouped.tolist()) == {3, -1}
    assert field.owners == {0: 3, 1: 0}


def test_the_labels_follow_the_conditions():
    """The field sees the frame's kept predictions and nothing else: a
    prediction the matcher did not keep gives its instance no density (it
    is dropped); one moved along its rays moves the label with it, one
    moved off them leaves the instance without density."""
    predictions, matches = conditions()
    divider_only = InstanceMatches('s/000', 2, [0], [3], [3], [0], [0.1],
                                   [0.1], [0.0])
    labeler, labels = label(given=(predictions, {'s/000': divider_only}))
    assert labels.labels.tolist() == [0]
    assert labeler.stats['empty'] == 1
    # the divider's prediction at 0.8 of its depth along the same rays:
    # its label moves there (y -1.6 m, z 0.62 m instead of -2 and 0.4)
    _, base = label()
    _, nearer = label(given=conditions(divider_depth=0.8))
    assert sorted(nearer.labels.tolist()) == [0, 2]
    camera = CAM2EGO[:3, 3]
    expected = camera + 0.8 * (ELEMENTS[3][1][0] - camera)
    divider = nearer.points[nearer.labels == 0][0]
    np.testing.assert_allclose(np.median(divider[:, 1:], axis=0),
                               expected[1:], atol=0.05)
    np.testing.assert_allclose(nearer.points[nearer.labels == 2],
                               base.points[base.labels == 2])
    # 2 m to the side of its rays: nothing there
    labeler, moved = label(given=conditions(divider_shift=(0.0, 2.0, 0.0)))
    assert moved.labels.tolist() == [2] and labeler.stats['empty'] == 1


def test_ray_subset_and_settings():
    full, _ = label()
    labeler, labels = label(max_rays=20)
    assert labeler.stats['rays'] == 20 < full.stats['rays']
    assert sorted(labels.labels.tolist()) == [0, 2]
    with pytest.raises(ValueError, match='fallback'):
        NeRFLabeler(fallback='previous')
    with pytest.raises(ValueError, match='select'):
        NeRFLabeler(select='median')
