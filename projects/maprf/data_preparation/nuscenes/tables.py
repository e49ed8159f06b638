"""Reading the nuScenes tables a map conversion needs, as plain JSON.

``ROOT/<version>/`` holds the official tables (``scene``, ``sample``,
``sample_data``, ``ego_pose``, ``calibrated_sensor``, ``sensor``, ``log``,
and others this converter does not read: annotations, instances, maps).
Reading only these seven (rather than opening the devkit's ``NuScenes``,
which loads all thirteen, annotations included) keeps the conversion
lighter and lets every error name its file: a missing table
(``FileNotFoundError``), a table that is not JSON, not a list of records
or lacks a field, or a scene name or log location that cannot be a file
name (they become folder and file names; ``ValueError``). Only the fields
listed in :data:`REQUIRED` are needed (``prev`` of a sweep is optional).

Frames: ``ego_pose`` is ego (x forward, y left, z up, the rear axle's
centre on the ground) to global (the location's map frame, metres);
``calibrated_sensor`` is sensor to ego; cameras have OpenCV axes (x right,
y down, z forward); rotations are (w, x, y, z) quaternions.
"""
import os.path as osp
from dataclasses import dataclass
from typing import Dict, List

import numpy as np
import torch

from ...geometry import make_transform, rotation_from_quaternion
from ...utils import check_path_name, read_json

__all__ = ['REQUIRED', 'NuScenesTables', 'read_table', 'read_tables',
           'pose_matrix']

#: The tables read and the fields each record must have.
REQUIRED = {
    'scene': ('token', 'name', 'log_token'),
    'sample': ('token', 'timestamp', 'scene_token'),
    'sample_data': ('token', 'sample_token', 'ego_pose_token',
                    'calibrated_sensor_token', 'timestamp', 'filename',
                    'is_key_frame'),
    'ego_pose': ('token', 'translation', 'rotation'),
    'calibrated_sensor': ('token', 'sensor_token', 'translation',
                          'rotation', 'camera_intrinsic'),
    'sensor': ('token', 'channel'),
    'log': ('token', 'location'),
}


def read_table(path: str, fields) -> List[dict]:
    """One table: a JSON list of records with the given fields.

    Args:
        path (str): the table's JSON file.
        fields (Sequence[str]): fields every record must have.

    Returns:
        list[dict]: the records.
    """
    records = read_json(path, 'nuScenes table')
    if not isinstance(records, list):
        raise ValueError(f'{path}: a nuScenes table is a JSON list of '
                         'records')
    for i, record in enumerate(records):
        if not isinstance(record, dict):
            raise ValueError(f'{path}: record {i} is not a JSON object')
        missing = [k for k in fields if k not in record]
        if missing:
            raise ValueError(f'{path}: record {i} lacks the fields '
                             f'{missing}')
    return records


@dataclass
class NuScenesTables:
    """The tables, indexed.

    Attributes:
        root (str): the dataset root (``filename`` fields are relative to
            it).
        table_root (str): ``ROOT/<version>``, for error messages.
        scenes (dict): scene name -> scene record.
        samples (dict): scene token -> that scene's sample records, in
            time order.
        keyframes (dict): sample token -> channel -> the keyframe
            ``sample_data`` record of that sensor.
        sample_data (dict): token -> ``sample_data`` record.
        ego_poses (dict): token -> ``ego_pose`` record.
        calibrations (dict): token -> ``calibrated_sensor`` record.
        channels (dict): calibrated sensor token -> channel name.
        logs (dict): token -> ``log`` record.
    """

    root: str
    table_root: str
    scenes: Dict[str, dict]
    samples: Dict[str, List[dict]]
    keyframes: Dict[str, Dict[str, dict]]
    sample_data: Dict[str, dict]
    ego_poses: Dict[str, dict]
    calibrations: Dict[str, dict]
    channels: Dict[str, str]
    logs: Dict[str, dict]

    def table(self, name: str) -> str:
        """The path of a table, for error messages.

        Args:
            name (str): e.g. ``'sample_data'``.

        Returns:
            str: ``ROOT/<version>/<name>.json``.
        """
        return osp.join(self.table_root, f'{name}.json')


def _by_token(records) -> Dict[str, dict]:
    return {r['token']: r for r in records}


def read_tables(root: str, version: str) -> NuScenesTables:
    """Reads and indexes the tables of one release.

    Args:
        root (str): the dataset root (``ROOT/<version>/*.json``,
            ``ROOT/samples``, ``ROOT/sweeps``, ``ROOT/maps``).
        version (str): e.g. ``'v1.0-trainval'`` or ``'v1.0-mini'``.

    Returns:
        NuScenesTables
    """
    table_root = osp.join(root, version)
    if not osp.isdir(table_root):
        raise FileNotFoundError(
            f'nuScenes tables not found: {table_root} (is {root} the '
            f'dataset root and {version} the version?)')
    tables = {name: read_table(osp.join(table_root, f'{name}.json'), fields)
              for name, fields in REQUIRED.items()}
    for name, field in (('scene', 'name'), ('log', 'location')):
        for record in tables[name]:  # they become file names
            check_path_name(record[field],
                            f'{osp.join(table_root, name)}.json: the '
                            f'{field} of {name} {record["token"]}')
    sensors = {r['token']: r['channel'] for r in tables['sensor']}
    channels = {}
    for record in tables['calibrated_sensor']:
        if record['sensor_token'] not in sensors:
            raise ValueError(
                f'{osp.join(table_root, "calibrated_sensor.json")}: '
                f'calibration {record["token"]} names the sensor '
                f'{record["sensor_token"]}, which sensor.json lacks')
        channels[record['token']] = sensors[record['sensor_token']]
    samples = {}
    for record in sorted(tables['sample'], key=lambda r: r['timestamp']):
        samples.setdefault(record['scene_token'], []).append(record)
    keyframes = {}
    for record in tables['sample_data']:
        if record['is_key_frame']:
            channel = channels.get(record['calibrated_sensor_token'])
            keyframes.setdefault(record['sample_token'], {})[channel] = record
    return NuScenesTables(
        root, table_root, {r['name']: r for r in tables['scene']}, samples,
        keyframes, _by_token(tables['sample_data']),
        _by_token(tables['ego_pose']),
        _by_token(tables['calibrated_sensor']), channels,
        _by_token(tables['log']))


def pose_matrix(record: dict) -> np.ndarray:
    """The 4 x 4 transform of a record's ``rotation`` (w, x, y, z) and
    ``translation`` (metres), e.g. an ``ego_pose`` (ego to global) or a
    ``calibrated_sensor`` (sensor to ego).

    Args:
        record (dict): the record.

    Returns:
        ndarray: (4, 4) float64.
    """
    q = torch.tensor(record['rotation'], dtype=torch.float64)
    t = torch.tensor(record['translation'], dtype=torch.float64)
    return make_transform(rotation_from_quaternion(q), t).numpy()
