"""A constructed multi-view scene for the MC-NeRF tests: a line above the
ground, seen by cameras of several frames (labelled rays
through it, background rays through the space around it), and a map
prediction of it at the wrong height (on the ground)."""
import numpy as np

from projects.maprf.structures import (NO_CLASS, NO_INSTANCE, LabelledRays,
                                       MapElements, MapPrediction,
                                       resample_polylines)

LINE = np.array([[10.0, -4.0, 0.0], [14.0, 4.0, 0.0]])
CAMERAS = np.array([[-4.0, 0.0, 1.5], [0.0, 0.5, 1.5], [4.0, -0.5, 1.5],
                    [8.0, 0.0, 1.5]])


def _rays(camera, targets, classes, instances, image):
    directions = targets - camera
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    count = len(targets)
    return LabelledRays(np.repeat(camera[None], count, 0), directions,
                        classes, instances, np.full(count, image),
                        np.zeros((count, 2)), np.zeros(count), ['s/000'])


def _line_distance(origin, directions, line):
    """Closest approach of rays from ``origin`` to points of ``line``."""
    rel = line[None] - origin  # (1, L, 3)
    along = (rel * directions[:, None]).sum(-1)
    gap = rel - along[..., None] * directions[:, None]
    return np.linalg.norm(gap, axis=-1).min(1)


def height_scene(height=0.5, seed=0, labelled=60, background=240):
    """Labelled rays through the line at ``height`` m and background rays
    through the space around it (at least 0.2 m from it) of every camera,
    as one LabelledRays (``cameras`` numbers the camera: one image
    each)."""
    rng = np.random.default_rng(seed)
    dense = resample_polylines([LINE + [0.0, 0.0, height]], 400)[0]
    parts = []
    for image, camera in enumerate(CAMERAS):
        on_line = dense[rng.choice(len(dense), labelled, replace=False)]
        parts.append(_rays(camera, on_line, np.zeros(labelled),
                           np.ones(labelled), image))
        box = rng.uniform([7.0, -7.0, -0.5], [17.0, 7.0, height + 1.0],
                          (background * 2, 3))
        rays = _rays(camera, box, np.full(len(box), NO_CLASS),
                     np.full(len(box), NO_INSTANCE), image)
        far = _line_distance(camera, rays.directions, dense) > 0.2
        parts.append(rays.select(np.flatnonzero(far)[:background]))
    return LabelledRays.concatenate(parts)


def wrong_height_prediction(instance_dims=16, seed=0):
    """The line predicted on the ground (z = 0), 20 points."""
    points = resample_polylines([LINE], 20)
    features = np.random.default_rng(seed).normal(size=(1, instance_dims))
    return MapPrediction('s/000', MapElements([0], points, [0.9]),
                         features.astype(np.float32))
