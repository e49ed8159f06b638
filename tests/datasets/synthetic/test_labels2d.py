"""2D labels are the exact projections of the frame's GT elements."""
import numpy as np
import torch
from scipy.spatial import cKDTree

from projects.maprf.datasets.synthetic import (WorldSettings, build_scene,
                                               load_rig)
from projects.maprf.datasets.synthetic.generator import frame_elements
from projects.maprf.datasets.synthetic.labels2d import project_labels
from projects.maprf.datasets.synthetic.renderer import Renderer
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


def test_labels_are_exact_projections_of_gt():
    settings = WorldSettings(image_scale=0.08)
    world, poses, _ = build_scene(np.random.default_rng(7), settings)
    rig = load_rig('nuscenes', settings.image_scale)
    renderer = Renderer(world, rig)
    checked = 0
    for f in (5, 25):
        pieces = frame_elements(world.elements, poses[f], settings.pc_range)
        assert pieces
        _, distances = renderer.render(poses[f], 0)
        semantic, instance = project_labels(pieces, rig, distances, 1,
                                            spacing=0.01)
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
