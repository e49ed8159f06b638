"""A nuScenes dataset root around the real scene-0061 keyframe
(``tests/data/nuscenes``, read-only; everything is linked or written into
a temporary folder):

- ``samples`` -> the fixture's 6 camera images and LiDAR sweep;
- ``v1.0-mini/``: the fixture's tables plus a ``log.json`` (the fixture
  has no log table; scene-0061 was driven in singapore-onenorth);
- ``maps/expansion/singapore-onenorth.json``: a small map expansion
  built here from the real one-north drivable-area polygons near the ego
  (split in two by a line through the ego: the part west of it as
  ``road_segment`` records, the part east of it as ``lane`` records, so
  the boundary is right only if both layers are united), plus synthetic
  dividers and crossings placed in the ego frame.
"""
import json
import os
import os.path as osp

import numpy as np
import shapely
from pyquaternion import Quaternion

REPO = osp.dirname(osp.dirname(osp.abspath(__file__)))
FIXTURE = osp.join(REPO, 'tests', 'data', 'nuscenes')
KEYFRAME = osp.join(FIXTURE, 'scene-0061-keyframe')
DRIVABLE = osp.join(FIXTURE, 'maps', 'drivable_area',
                    'onenorth_drivable_area.json')
LOCATION = 'singapore-onenorth'
LOG_TOKEN = '7e25a2c8ea1f41c5b0da1e69ecfa71a2'
LIDAR_POSE = '9d9bf11fb0e144c8b446d54a8a00184f'
TABLES = ('attribute', 'calibrated_sensor', 'category', 'ego_pose',
          'sample', 'sample_data', 'scene', 'sensor', 'visibility')
#: Synthetic elements in the keyframe's ego frame (x forward, y left).
DIVIDERS = {'road_divider': [[(-25, 1.6), (25, 1.6)]],
            'lane_divider': [[(-25, -1.8), (0, -1.8), (25, -1.9)],
                             [(-20, 5.0), (20, 5.2)]]}
#: Two overlapping crossings (one after merging) and one apart.
CROSSINGS = [[(8, -6), (12, -6), (12, 0), (8, 0)],
             [(8.5, -1), (12.5, -1), (12.5, 5), (8.5, 5)],
             [(-14, -4), (-10, -4), (-10, 4), (-14, 4)]]


def ego_pose():
    """(4, 4) ego to global of the LiDAR keyframe (pyquaternion)."""
    with open(osp.join(KEYFRAME, 'v1.0-test', 'ego_pose.json')) as f:
        pose = {p['token']: p for p in json.load(f)}[LIDAR_POSE]
    out = np.eye(4)
    out[:3, :3] = Quaternion(pose['rotation']).rotation_matrix
    out[:3, 3] = pose['translation']
    return out


def drivable_area():
    """The real one-north drivable area (shapely, global frame)."""
    with open(DRIVABLE) as f:
        return shapely.make_valid(shapely.geometry.shape(json.load(f)))


class _Writer:
    """Collects node, line and polygon records."""

    def __init__(self):
        self.spec = {k: [] for k in (
            'node', 'line', 'polygon', 'road_divider', 'lane_divider',
            'ped_crossing', 'road_segment', 'lane')}

    def nodes(self, xy):
        tokens = []
        for x, y in np.asarray(xy, float):
            tokens.append(f'n{len(self.spec["node"])}')
            self.spec['node'].append(dict(token=tokens[-1], x=x, y=y))
        return tokens

    def line(self, layer, xy):
        token = f'l{len(self.spec["line"])}'
        self.spec['line'].append(dict(token=token,
                                      node_tokens=self.nodes(xy)))
        self.spec[layer].append(dict(token=f'{layer}{token}',
                                     line_token=token))

    def polygon(self, layer, polygon):
        token = f'p{len(self.spec["polygon"])}'
        self.spec['polygon'].append(dict(
            token=token,
            exterior_node_tokens=self.nodes(polygon.exterior.coords[:-1]),
            holes=[dict(node_tokens=self.nodes(h.coords[:-1]))
                   for h in polygon.interiors]))
        self.spec[layer].append(dict(token=f'{layer}{token}',
                                     polygon_token=token))


def map_expansion(pose, drivable):
    """The test's map expansion JSON object (module docstring), from the
    drivable area (shapely, global frame) and the ego pose (4, 4)."""
    writer = _Writer()

    def to_global(xy):
        xy = np.asarray(xy, float)
        return xy @ pose[:2, :2].T + pose[:2, 3]

    x, y = pose[:2, 3]
    near = drivable.intersection(shapely.box(x - 70, y - 70, x + 70,
                                                    y + 70))
    for layer, half in (('road_segment', shapely.box(x - 500, y - 500, x,
                                                     y + 500)),
                        ('lane', shapely.box(x, y - 500, x + 500, y + 500))):
        for part in shapely.get_parts(near.intersection(half)):
            if part.geom_type == 'Polygon' and part.area > 0:
                writer.polygon(layer, part)
    for layer, lines in DIVIDERS.items():
        for line in lines:
            writer.line(layer, to_global(line))
    for corners in CROSSINGS:
        writer.polygon('ped_crossing', shapely.Polygon(to_global(corners)))
    return dict(version='1.3', **writer.spec)


def make_nuscenes_root(dest):
    """Builds the root in ``dest`` (module docstring).

    Returns:
        dict: ``root`` (str), ``ego2global`` (4, 4) and ``drivable`` (the
        real drivable area within 100 m, shapely, global frame).
    """
    dest = str(dest)
    os.symlink(osp.abspath(osp.join(KEYFRAME, 'original')),
               osp.join(dest, 'samples'))
    tables = osp.join(dest, 'v1.0-mini')
    os.makedirs(tables)
    for name in TABLES:
        os.symlink(osp.abspath(osp.join(KEYFRAME, 'v1.0-test',
                                        f'{name}.json')),
                   osp.join(tables, f'{name}.json'))
    with open(osp.join(tables, 'log.json'), 'w') as f:
        json.dump([dict(token=LOG_TOKEN, logfile='n015-2018-07-24-11-22-45'
                        '+0800', vehicle='n015', date_captured='2018-07-24',
                        location=LOCATION)], f)
    pose = ego_pose()
    x, y = pose[:2, 3]
    drivable = drivable_area().intersection(
        shapely.box(x - 100, y - 100, x + 100, y + 100))
    os.makedirs(osp.join(dest, 'maps', 'expansion'))
    with open(osp.join(dest, 'maps', 'expansion', f'{LOCATION}.json'),
              'w') as f:
        json.dump(map_expansion(pose, drivable), f)
    return dict(root=dest, ego2global=pose, drivable=drivable)


def linked_copy(source, dest, replace=()):
    """A root whose entries link to ``source``'s, except the relative
    paths in ``replace`` (and the folders above them), which are real
    folders of links (the replaced file itself left out, for the caller
    to write or leave missing).

    Args:
        source (str): a root made by :func:`make_nuscenes_root`.
        dest (str): the new root (created).
        replace (Sequence[str]): relative file paths to leave out.

    Returns:
        str: ``dest``.
    """
    def copy(src, dst, rel):
        os.makedirs(dst, exist_ok=True)
        for name in os.listdir(src):
            path = osp.join(rel, name) if rel else name
            if path in replace:
                continue
            if any(r.startswith(path + os.sep) for r in replace):
                copy(osp.join(src, name), osp.join(dst, name), path)
            else:
                os.symlink(osp.realpath(osp.join(src, name)),
                           osp.join(dst, name))

    copy(source, str(dest), '')
    return str(dest)
