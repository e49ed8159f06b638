"""2D labels are the exact projections of the frame's GT elements, at the
images' resolution or finer (occluded with the image-resolution
distances), within the annotator's distance."""
import numpy as np
import pytest
import torch
from scipy.spatial import cKDTree

from projects.maprf.data_preparation.converters import (frame_elements,
                                                        load_rig,
                                                        project_labels,
                                                        scale_rig)
from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                       build_scene)
from projects.maprf.data_preparation.synthetic.renderer import Renderer
from projects.maprf.geometry import (intersect_rays_boxes,
                                     intersect_rays_height_field,
                                     project_points)
from projects.maprf.structures import (NO_CLASS, polyline_lengths,
                                       resample_polylines)


def dense(points, spacing=0.01):
    num = int(polyline_lengths([points])[0] / spacing) + 2
    return resample_polylines([points], num)[0]


def reached(renderer, pose, centre, samples, tolerance=0.3):
    """(M,) True where the segment from the camera centre to a sample (ego
    frame) is not blocked by the terrain or a vehicle (exact ray casts)."""
    world = samples @ pose[:3, :3].T + pose[:3, 3]
    origin = np.broadcast_to(pose[:3, :3] @ centre + pose[:3, 3],
                             world.shape)
    span = np.linalg.norm(world - origin, axis=1)
    direction = (world - origin) / span[:, None]
    o = torch.from_numpy(np.ascontiguousarray(origin)).float()
    d = torch.from_numpy(direction).float()
    t, hit = intersect_rays_height_field(o, d, renderer.field,
                                         float(span.max()) + 1)
    t = torch.where(hit, t, torch.full_like(t, float('inf'))).numpy()
    if len(renderer.boxes):
        t_box, _ = intersect_rays_boxes(o, d, renderer.boxes)
        t = np.minimum(t, t_box.numpy())
    return t >= span - tolerance


@pytest.mark.parametrize('label_scale', [1, 3])
def test_labels_are_exact_projections_of_gt(label_scale):
    settings = WorldSettings(image_scale=0.08)
    world, poses, _ = build_scene(np.random.default_rng(7), settings)
    image_rig = load_rig('nuscenes', settings.image_scale)
    renderer = Renderer(world, image_rig)
    rig = scale_rig(image_rig, label_scale)  # the labels' cameras
    checked = 0
    for f in (5, 25):
        pieces = frame_elements(world.elements, poses[f], settings.pc_range)
        assert pieces
        _, distances = renderer.render(poses[f], 0)  # image resolution
        semantic, instance = project_labels(pieces, rig, distances, 1,
                                            spacing=0.01)
        assert semantic[0].shape == tuple(rig.sizes[0][::-1])
        for k in range(len(rig)):
            w, h = rig.sizes[k]
            samples, owners = [], []
            for i, (_, _, points) in enumerate(pieces):
                d = dense(points)
                samples.append(d)
                owners.append(np.full(len(d), i))
            samples, owners = np.concatenate(samples), np.concatenate(owners)
            uv, depth = project_points(torch.from_numpy(samples),
                                       torch.from_numpy(rig.K[k]),
                                       torch.from_numpy(rig.cam2ego[k]))
            uv, depth = uv.numpy(), depth.numpy()
            front = depth > 0.1
            # every labelled pixel lies on a projected GT element of that
            # instance and class
            ids = np.array([p[0] for p in pieces])[owners]
            labels = np.array([p[1] for p in pieces])[owners]
            for instance_id in np.unique(instance[k][instance[k] > 0]):
                rows, cols = np.nonzero(instance[k] == instance_id)
                kinds = np.unique(semantic[k][rows, cols])
                mine = front & (ids == instance_id) & (labels == kinds[0])
                assert len(kinds) == 1 and mine.any()
                gap = cKDTree(uv[mine]).query(np.stack([cols, rows], 1))[0]
                assert gap.max() <= 1.0, (k, instance_id, gap.max())
                checked += len(rows)
            # every GT sample that a ray from the camera reaches unblocked
            # (terrain and vehicles) is labelled, within a pixel
            pixel = np.round(uv).astype(int)
            inside = front & (pixel[:, 0] >= 1) & (pixel[:, 0] < w - 1) & (
                pixel[:, 1] >= 1) & (pixel[:, 1] < h - 1)
            visible = inside & reached(renderer, poses[f],
                                       rig.cam2ego[k][:3, 3], samples)
            if visible.any():
                labelled = np.zeros(visible.sum(), dtype=bool)
                for dr in (-1, 0, 1):
                    for dc in (-1, 0, 1):
                        labelled |= semantic[k][pixel[visible, 1] + dr,
                                                pixel[visible, 0] +
                                                dc] != NO_CLASS
                assert labelled.mean() > 0.99, (k, labelled.mean())
    assert checked > 200


def test_without_distances_nothing_hides_a_label():
    rig = load_rig('nuscenes', 0.05)
    line = np.stack([np.linspace(4, 20, 30), np.full(30, -1.0),
                     np.zeros(30)], 1)  # on the ground ahead, ego frame
    ring = np.array([[8, 2, 0], [10, 2, 0], [10, 4, 0], [8, 4, 0],
                     [8, 2, 0]], float)
    pieces = [(3, 0, line), (7, 1, ring)]
    unseen = [np.full((h, w), np.inf) for w, h in rig.sizes]
    semantic, instance = project_labels(pieces, rig)
    expected = project_labels(pieces, rig, unseen)
    for k in range(len(rig)):
        np.testing.assert_array_equal(semantic[k], expected[0][k])
        np.testing.assert_array_equal(instance[k], expected[1][k])
    front = rig.names.index('CAM_FRONT')
    assert set(np.unique(instance[front])) == {0, 3, 7}
    assert set(np.unique(semantic[front])) == {0, 1, NO_CLASS}
    # a wall 1 m before every camera hides everything, also when its
    # distances come at a coarser resolution than the labels
    wall = [np.ones((h, w)) for w, h in rig.sizes]
    hidden, _ = project_labels(pieces, rig, wall)
    assert all((s == NO_CLASS).all() for s in hidden)
    hidden, _ = project_labels(pieces, scale_rig(rig, 3), wall)
    assert all((s == NO_CLASS).all() for s in hidden)


def test_the_annotator_labels_up_to_its_distance():
    rig = load_rig('nuscenes', 0.05)
    front = rig.names.index('CAM_FRONT')
    centre = rig.cam2ego[front][:3, 3]
    # straight ahead of the front camera, from 5 to 80 m
    line = centre + np.stack([np.linspace(5, 80, 200), np.zeros(200),
                              np.full(200, -centre[2])], 1)
    near, _ = project_labels([(3, 0, line)], rig, max_distance=40.0)
    full, _ = project_labels([(3, 0, line)], rig)
    rows = np.nonzero((full[front] == 0).any(1))[0]
    kept = np.nonzero((near[front] == 0).any(1))[0]
    # the far part projects near the horizon, higher in the image
    assert kept.min() > rows.min() and kept.max() == rows.max()
    uv = torch.from_numpy(line[None, np.searchsorted(line[:, 0] - centre[0],
                                                      40.0)])
    horizon, _ = project_points(uv, torch.from_numpy(rig.K[front]),
                                torch.from_numpy(rig.cam2ego[front]))
    assert abs(kept.min() - float(horizon[0, 1])) <= 2
