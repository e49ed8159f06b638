"""One synthetic scene: roads, terrain and the road surface on it, the
ego's drive, parked and stopped vehicles, and the scene's look (exposure,
white balance, sky, sun)."""
from dataclasses import dataclass, field, fields

import numpy as np

from ..converters import WorldElement
from .raster import paint_world
from .road_features import RoadFeatures
from .road_network import EXTENT, random_layout
from .road_surface import RoadSurface
from .terrain import random_terrain
from .trajectory import poses_along, random_path
from .world import SceneWorld

__all__ = ['WorldSettings', 'build_scene']

#: Raster margin around the drive: what the cameras can see, metres.
VIEW_MARGIN = 75.0


@dataclass
class WorldSettings:
    """Settings of a synthetic world (one dataset).

    Attributes:
        terrain (str): 'hilly', 'flat' or 'mixed'.
        rig (str): camera rig, 'nuscenes', 'av2' or a rig JSON file.
        image_scale (float): image size relative to the rig's full
            resolution (0.07: 112 x 63 for nuScenes cameras).
        frames (int): frames per scene, 20 to 100 (the roads are long
            enough for 10 s at the highest speed).
        fps (float): frame rate, Hz.
        max_vehicles (int): at most this many vehicles per scene.
        label_width (int): width of the 2D label lines, label pixels.
        resolution (float): world raster cell size, metres.
        pc_range (tuple): x_min, y_min, z_min, x_max, y_max, z_max of the
            perception range, ego frame, metres.
        neighbour_offsets (tuple): auxiliary frame offsets, seconds.
        label_scale (float): 2D label size relative to the images (3: 336
            x 189 labels of 112 x 63 images), > 0.
        annotator_distance (float): the 2D labels show every visible map
            element within this distance of the camera, metres.
        features (dict): :class:`RoadFeatures` switched off, e.g.
            ``dict(medians=False)`` (default: the world has them all);
            kept as the off ones only.
    """

    terrain: str = 'hilly'
    rig: str = 'nuscenes'
    image_scale: float = 0.07
    frames: int = 40
    fps: float = 10.0
    max_vehicles: int = 5
    label_width: int = 2
    resolution: float = 0.1
    pc_range: tuple = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)
    neighbour_offsets: tuple = (-2.0, 2.0)
    label_scale: float = 3.0
    annotator_distance: float = 60.0
    features: dict = field(default_factory=dict)

    def __post_init__(self):
        if not 20 <= self.frames <= 100:
            raise ValueError(f'a scene has 20 to 100 frames, got '
                             f'{self.frames}')
        if not self.label_scale > 0 or not self.annotator_distance > 0:
            raise ValueError(f'label_scale and annotator_distance must be '
                             f'> 0, got {self.label_scale} and '
                             f'{self.annotator_distance}')
        known = [f.name for f in fields(RoadFeatures)]
        for name, on in self.features.items():
            if name not in known or not isinstance(on, bool):
                raise ValueError(f'world features: {name!r}={on!r} is not '
                                 f'one of {known} with a True/False value')
        self.features = {k: False for k, on in self.features.items()
                         if not on}
        self.pc_range = tuple(float(v) for v in self.pc_range)
        self.neighbour_offsets = tuple(
            float(v) for v in self.neighbour_offsets)


def _vehicles(rng, layout, used_lanes, path, bounds, max_vehicles):
    lanes = [lane for lane in layout.lanes + layout.side_lanes
             if not any(lane is u for u in used_lanes)]
    boxes = []
    for _ in range(int(rng.integers(0, max_vehicles + 1)) if lanes else 0):
        lane = lanes[int(rng.integers(0, len(lanes)))]
        i = int(rng.integers(1, len(lane.points) - 1))
        centre = lane.points[i]
        if not (bounds[0] < centre[0] < bounds[2]
                and bounds[1] < centre[1] < bounds[3]):
            continue
        if np.min(np.linalg.norm(path - centre, axis=1)) < 4.0:
            continue
        d = lane.points[i + 1] - lane.points[i - 1]
        size = (rng.uniform(4.0, 5.2), rng.uniform(1.8, 2.1),
                rng.uniform(1.4, 1.9))
        boxes.append([centre[0], centre[1], 0.0, *size,
                      np.arctan2(d[1], d[0])])
    return np.array(boxes, np.float64).reshape(-1, 7)


def _appearance(rng):
    gain = rng.uniform(0.8, 1.25) * rng.uniform(0.92, 1.08, 3)
    elevation = np.deg2rad(rng.uniform(25, 70))
    azimuth = rng.uniform(0, 2 * np.pi)
    return dict(
        gain=gain.tolist(),
        sky_horizon=(np.array([0.78, 0.82, 0.88]) *
                     rng.uniform(0.85, 1.05, 3)).tolist(),
        sky_zenith=(np.array([0.35, 0.52, 0.82]) *
                    rng.uniform(0.8, 1.1, 3)).tolist(),
        sun=[np.cos(elevation) * np.cos(azimuth),
             np.cos(elevation) * np.sin(azimuth), np.sin(elevation)])


def build_scene(rng: np.random.Generator, settings: WorldSettings):
    """A random scene and the ego's drive through it.

    Args:
        rng (Generator): the scene's random generator.
        settings (WorldSettings): the world's settings.

    Returns:
        tuple: ``world`` (SceneWorld), ``ego2global`` (T, 4, 4) poses and
        ``timestamps`` (T,) seconds.
    """
    layout = random_layout(rng, RoadFeatures(**settings.features))
    surface = RoadSurface(random_terrain(rng, settings.terrain),
                          layout.profiles)
    path, used = random_path(rng, layout)
    timestamps = np.arange(settings.frames) / settings.fps
    speed = np.clip(rng.uniform(6, 13) + rng.uniform(-1, 1) * timestamps, 3,
                    16)
    poses = poses_along(path, timestamps, speed, surface)
    lo = np.maximum(poses[:, :2, 3].min(0) - VIEW_MARGIN, -EXTENT)
    hi = np.minimum(poses[:, :2, 3].max(0) + VIEW_MARGIN, EXTENT)
    bounds = (lo[0], lo[1], hi[0], hi[1])
    raster = paint_world(rng, layout.description, surface, bounds,
                         settings.resolution)
    elements = []
    for label, xy in layout.elements:
        inside = ((xy[:, 0] > lo[0]) & (xy[:, 0] < hi[0]) &
                  (xy[:, 1] > lo[1]) & (xy[:, 1] < hi[1]))
        if inside.any():
            elements.append(
                WorldElement(len(elements) + 1, label,
                             np.column_stack([xy, surface(*xy.T)])))
    vehicles = _vehicles(rng, layout, used, path, bounds,
                         settings.max_vehicles)
    if len(vehicles):
        vehicles[:, 2] = surface(vehicles[:, 0],
                                 vehicles[:, 1]) + vehicles[:, 5] / 2 + 0.05
    colours = rng.uniform(0.05, 0.9, size=(len(vehicles), 3))
    world = SceneWorld(raster, elements, vehicles, colours,
                       _appearance(rng))
    return world, poses, timestamps
