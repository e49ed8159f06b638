"""The MC-NeRF end to end: shapes and gradients of a rendering, empty
space, and the known-height recovery on a constructed multi-view scene
with the shipped CPU settings."""
import os.path as osp

import numpy as np
import pytest
import torch
from height_scene import CAMERAS, height_scene, wrong_height_prediction
from mmengine.config import Config

from projects.maprf.registry import MODELS
from projects.maprf.self_training import NeRFTrainSettings
from projects.maprf.self_training.stages import train_nerf
from projects.maprf.structures import MapElements, MapPrediction
from projects.maprf.utils import ThreadGovernor


def small_nerf(**kw):
    return MODELS.build(dict(
        type='MCNeRF', instance_dims=16,
        encoding=dict(bands=4, min_wavelength=0.5, max_wavelength=20.0),
        **kw))


def tensors(rays):
    return (torch.as_tensor(rays.origins, dtype=torch.float32),
            torch.as_tensor(rays.directions, dtype=torch.float32),
            torch.zeros(len(rays), dtype=torch.long))


def test_rendering_shapes_and_gradients():
    torch.manual_seed(0)
    nerf = small_nerf(radius=1.5)
    rays = height_scene(labelled=10, background=20)
    origins, directions, frames = tensors(rays)
    points = nerf.neural_points([wrong_height_prediction()])
    assert len(points) == 20 and points.num_frames == 1
    out = nerf.render(origins, directions, frames, points)
    assert out.semantics.shape == (len(rays), 3)
    assert out.embeddings.shape == (len(rays), 8)
    assert ((out.opacity >= 0) & (out.opacity <= 1 + 1e-6)).all()
    assert (out.semantics <= out.opacity[:, None] + 1e-6).all()
    losses = nerf.loss(out, torch.as_tensor(rays.classes),
                       torch.as_tensor(rays.instances),
                       torch.as_tensor(rays.cameras))
    sum(losses.values()).backward()
    for name in ('f1', 'f2', 'f3', 'f4', 'f5', 'f6', 'f7'):
        grads = [p.grad for p in getattr(nerf.field, name).parameters()]
        assert all(g is not None and torch.isfinite(g).all()
                   for g in grads), name
        assert sum(g.abs().sum() for g in grads) > 0, name


def test_frame_without_points_renders_nothing():
    nerf = small_nerf()
    empty = MapPrediction('s/001', MapElements.empty(20, 3, True),
                          np.zeros((0, 16), np.float32))
    rays = height_scene(labelled=5, background=5)
    origins, directions, _ = tensors(rays)
    points = nerf.neural_points([wrong_height_prediction(), empty])
    out = nerf.render_chunked(origins, directions,
                              torch.ones(len(rays), dtype=torch.long),
                              points)
    assert not out.hit.any() and (out.opacity == 0).all()
    assert (out.semantics == 0).all()


def labelled_heights(nerf, rays, prediction):
    origins, directions, frames = tensors(rays)
    out = nerf.render_chunked(origins, directions, frames,
                              nerf.neural_points([prediction]))
    labelled = (rays.classes == 0) & out.hit.numpy()
    points = (rays.origins + out.max_density_depth.numpy()[:, None] *
              rays.directions)
    return points[labelled, 2]


@pytest.fixture
def governed_threads():
    """A thread governor for the training, as a round has (two spinning
    threads on a busy 2-core machine are several times slower than one);
    torch's thread count restored afterwards."""
    threads = torch.get_num_threads()
    yield ThreadGovernor(interval=1.0)
    torch.set_num_threads(threads)


def test_recovers_a_known_height_from_multi_view_labels(repo_root,
                                                        governed_threads):
    """The shipped CPU settings (configs/_base_/self_training/
    mc_nerf_cpu.py): its field (radius 2 m, 8 neighbours, the 0.5 m
    density prior, F1's offsets held to 1 cm) trained by
    :func:`train_nerf` with its ``nerf_train`` (AdamW 3e-3, weight decay,
    cosine decay) for 200 steps, as many as one shipped epoch over the
    default world (40 scenes of 40 frames, 8 frames a step); the rays are
    half its budget, for time (256 labelled and 256 background rays a step
    instead of 512 and 512: 64 + 64 from each of the 4 cameras). A line
    0.5 m up; the prediction that conditions the field lies on the ground
    and 1.5 m nearer the cameras, so the prior alone puts each ray's
    densest sample too high. Measured (torch seeds 0, 1, 2): untrained,
    median 0.645 m and 25 % of the rays within 0.1 m; trained, median
    0.561, 0.556 and 0.543 m, and 79, 88 and 95 % within 0.1 m."""
    spec = Config.fromfile(osp.join(
        repo_root, 'configs', '_base_', 'self_training',
        'mc_nerf_cpu.py')).self_training
    height = 0.5
    torch.manual_seed(0)
    nerf = MODELS.build(dict(spec.nerf.to_dict(), instance_dims=16))
    rays = height_scene(height=height,
                        labelled=spec.rays.labelled // (2 * len(CAMERAS)),
                        background=spec.rays.background // (2 * len(CAMERAS)))
    prediction = wrong_height_prediction()
    prediction.elements.points[..., 0] -= 1.5

    def errors():
        heights = labelled_heights(nerf, rays, prediction)
        assert len(heights) > 0.9 * (rays.classes == 0).sum()
        return np.abs(heights - height)

    untrained = errors()
    assert np.median(untrained) > 0.1 and np.mean(untrained < 0.1) < 0.4
    settings = NeRFTrainSettings.from_dict(
        dict(spec.nerf_train.to_dict(), epochs=200))
    report = train_nerf(nerf, {'s/000': rays}, {'s/000': prediction},
                        settings, progress=False, governor=governed_threads)
    assert report['steps'] == 200
    trained = errors()
    assert np.median(trained) < 0.1, np.median(trained)
    assert np.mean(trained < 0.1) > 0.6, np.mean(trained < 0.1)


def test_density_prior_peaks_where_the_ray_meets_the_prediction():
    # untrained, with the prior: each labelled ray's densest sample is
    # where it passes closest to the (ground) prediction; without it the
    # density is flat and its maximum anywhere in the chord
    torch.manual_seed(0)
    rays = height_scene(height=0.0, labelled=40, background=0)
    prediction = wrong_height_prediction()
    with_prior = small_nerf(radius=1.5, prior_width=0.3)
    heights = labelled_heights(with_prior, rays, prediction)
    assert len(heights) == len(rays)
    assert np.abs(heights).max() < 0.15
    with pytest.raises(ValueError, match='prior_width'):
        small_nerf(prior_width=0.0)


def test_densest_sample_of_a_group_keeps_to_its_own_element():
    # two bars across a ray, 5 m and 10 m ahead; the prior makes both
    # equally dense where the ray meets them: the ray's own group decides
    torch.manual_seed(0)
    nerf = small_nerf(radius=1.0, prior_width=0.2)
    bars = np.stack([np.linspace([5.0, -1.0, 0.0], [5.0, 1.0, 0.0], 20),
                     np.linspace([10.0, -1.0, 0.0], [10.0, 1.0, 0.0], 20)])
    prediction = MapPrediction('s/000', MapElements([0, 0], bars,
                                                    [0.9, 0.9]),
                               np.ones((2, 16), np.float32))
    points = nerf.neural_points([prediction])
    origins = torch.zeros(3, 3)
    directions = torch.tensor([[1.0, 0.0, 0.0]]).repeat(3, 1)
    frames = torch.zeros(3, dtype=torch.long)
    point_groups = torch.tensor([7, 9])[points.elements]
    density, depth = nerf.densest_in_groups(
        origins, directions, frames, points, torch.tensor([7, 9, 4]),
        point_groups)
    assert abs(depth[0] - 5.0) < 0.35 and abs(depth[1] - 10.0) < 0.35
    assert density[2] == 0 and depth[2] == 0  # a group with no points
    everything = nerf.render_chunked(origins, directions, frames, points)
    anyone, _ = nerf.densest_in_groups(origins, directions, frames, points,
                                       torch.full((3, ), -1), point_groups)
    torch.testing.assert_close(anyone, everything.max_density)


def test_densest_sample_of_a_frame_without_points_is_nothing():
    nerf = small_nerf()
    empty = MapPrediction('s/001', MapElements.empty(20, 3, True),
                          np.zeros((0, 16), np.float32))
    points = nerf.neural_points([empty])
    density, depth = nerf.densest_in_groups(
        torch.zeros(4, 3), torch.tensor([[1.0, 0.0, 0.0]]).repeat(4, 1),
        torch.zeros(4, dtype=torch.long), points, torch.full((4, ), 3),
        torch.zeros(0, dtype=torch.long))
    assert density.tolist() == [0.0] * 4 and depth.tolist() == [0.0] * 4


def test_densest_in_groups_equals_the_masked_evaluation_of_every_sample():
    # the field runs only at the samples of each ray's group: the same
    # maxima as evaluating every sample and masking afterwards
    torch.manual_seed(0)
    nerf = small_nerf(radius=1.5, prior_width=0.3)
    rays = height_scene(labelled=30, background=10)
    origins, directions, frames = tensors(rays)
    second = wrong_height_prediction()
    second.elements.points[..., 1] += 1.0  # a neighbour within the radius
    prediction = MapPrediction('s/000', MapElements(
        np.concatenate([wrong_height_prediction().elements.labels,
                        second.elements.labels]),
        np.concatenate([wrong_height_prediction().elements.points,
                        second.elements.points]), [0.9, 0.9]),
        np.ones((2, 16), np.float32))
    points = nerf.neural_points([prediction])
    point_groups = torch.tensor([3, 5])[points.elements]
    ray_groups = torch.tensor([3, 5, -1])[torch.arange(len(rays)) % 3]
    density, depth = nerf.densest_in_groups(origins, directions, frames,
                                            points, ray_groups, point_groups)
    with torch.no_grad():
        samples, every, _, _ = nerf._evaluate(origins, directions, frames,
                                              points)
    group = ray_groups[samples.rays]
    own = (group < 0) | (point_groups[samples.neighbours[:, 0]] == group)
    assert 0 < own.sum() < len(samples)  # the masks differ from everything
    best = torch.zeros(len(rays)).scatter_reduce_(
        0, samples.rays[own], every[own], 'amax', include_self=False)
    torch.testing.assert_close(density, best)
    assert (depth[density == 0] == 0).all()
