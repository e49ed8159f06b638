"""NeRFLabeler on a constructed frame: the max-density points of each
instance's rays become its label (grouped, fitted, clipped); instances
without density go to the fallback. The field is an oracle standing in
for a trained MC-NeRF: its density sits on the true elements (minus the
ones it is told to miss), so the test checks the labeler, not a field."""
import numpy as np
import pytest
import torch

from projects.maprf.geometry import project_points
from projects.maprf.label_generators import NeRFLabeler, SceneFrames
from projects.maprf.registry import LABEL_GENERATORS
from projects.maprf.structures import (NO_CLASS, InstanceMatches,
                                       MapElements, MapPrediction,
                                       RayRenderings, resample_polylines)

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


class NeuralPointsStub:
    """One neural point per condition (what the labeler reads of them)."""

    def __init__(self, elements):
        self.elements = elements


class OracleField:
    """Density 10 /m at the nearest approach of each ray to the true
    elements (except ``missing`` instances), none elsewhere."""

    device = torch.device('cpu')

    def __init__(self, missing=()):
        lines = [(inst, resample_polylines([line], 2000)[0])
                 for inst, (_, line) in ELEMENTS.items()
                 if inst not in missing]
        self.points = np.concatenate([line for _, line in lines])
        self.owners = np.concatenate([np.full(len(line), inst)
                                      for inst, line in lines])

    def neural_points(self, predictions):
        assert all(p.instance_features is not None for p in predictions)
        return NeuralPointsStub(torch.arange(len(predictions[0].elements)))

    def densest(self, origins, directions, groups=None):
        """Density and depth at each ray's nearest approach to the
        elements (to those of its group, where it has one)."""
        o, d = origins.double().numpy(), directions.double().numpy()
        rel = self.points[None] - o[:, None]
        along = (rel * d[:, None]).sum(-1)
        gap = np.linalg.norm(rel - along[..., None] * d[:, None], axis=-1)
        if groups is not None:
            groups = np.asarray(groups)[:, None]
            gap = np.where((groups < 0) | (self.owners[None] == groups), gap,
                           np.inf)
        best = gap.argmin(1)
        rows = np.arange(len(o))
        depth = torch.as_tensor(along[rows, best], dtype=torch.float32)
        density = torch.as_tensor(np.where(gap[rows, best] < 0.3, 10.0, 0.0),
                                  dtype=torch.float32)
        return density, depth

    def densest_in_groups(self, origins, directions, frames, points,
                          ray_groups, point_groups):
        self.grouped = ray_groups.numpy()
        self.point_groups = point_groups.tolist()
        return self.densest(origins, directions, ray_groups.numpy())

    def render_chunked(self, origins, directions, frames, points):
        density, depth = self.densest(origins, directions)
        zeros = torch.zeros(len(o := origins))
        return RayRenderings(torch.zeros(len(o), 3), torch.zeros(len(o), 8),
                             zeros, density, depth, depth,
                             torch.ones(len(o), dtype=torch.long))


def conditions():
    """A prediction of each element (too low by 0.3 m), matched to its
    instance."""
    points = resample_polylines([line - [0, 0, 0.3] for _, line in
                                 ELEMENTS.values()], 20)
    prediction = MapPrediction('s/000', MapElements(
        [0, 2], points, [0.9, 0.8]), np.ones((2, 4), np.float32))
    matches = InstanceMatches('s/000', 2, [0, 1], [3, 5], [3, 5], [0, 0],
                              [0.1, 0.2], [0.1, 0.1], [0.0, 0.1])
    return {'s/000': prediction}, {'s/000': matches}


def label(fallback='drop', missing=(), field=None, **kw):
    predictions, matches = conditions()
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
    labeler, labels = label('drop', missing=(5, ))
    assert labels.labels.tolist() == [0]
    assert labeler.stats['empty'] == 1 and labeler.stats['fallback'] == 0
    labeler, labels = label('prediction', missing=(5, ))
    assert sorted(labels.labels.tolist()) == [0, 2]
    boundary = labels.points[labels.labels == 2][0]
    assert np.abs(boundary[:, 2] - (-0.1)).max() < 1e-9  # as predicted
    assert labeler.stats['fallback'] == 1
    labeler, labels = label('ipm', missing=(5, ))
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
    assert field.point_groups == [3, 5]  # the conditions' matched instances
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
    assert field.point_groups == [3, 0]


def test_ray_subset_and_settings():
    full, _ = label()
    labeler, labels = label(max_rays=20)
    assert labeler.stats['rays'] == 20 < full.stats['rays']
    assert sorted(labels.labels.tolist()) == [0, 2]
    with pytest.raises(ValueError, match='fallback'):
        NeRFLabeler(fallback='previous')
    with pytest.raises(ValueError, match='select'):
        NeRFLabeler(select='median')
