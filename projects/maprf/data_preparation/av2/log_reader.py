"""Reading one Argoverse 2 sensor log with the official ``av2`` devkit.

A log folder (``ROOT/<split>/<log_id>/``) holds ``calibration/``
(``intrinsics.feather``, ``egovehicle_SE3_sensor.feather``),
``city_SE3_egovehicle.feather`` (ego poses, nanosecond timestamps),
``map/log_map_archive_*.json`` (the 3D vector map),
``map/*_ground_height_surface____*.npy`` with ``map/*___img_Sim2_city.json``
(the ground height at 30 cm) and
``sensors/{lidar,cameras/<camera>}/<timestamp_ns>.{feather,jpg}``.
Every reader names the file it could not read; the devkit's own errors
(pyarrow, JSON, KeyError) are turned into ``ValueError`` with the path.
Frames: ego (x forward, y left, z up, rear axle), city (the log's map
frame), cameras with OpenCV axes (x right, y down, z forward).
"""
from pathlib import Path
from typing import Callable, Optional, Sequence, Tuple

import numpy as np
import torch
from scipy import ndimage

from ...geometry import (HeightField, make_transform,
                         rotation_from_quaternion)
from ..converters import CameraRig

__all__ = [
    'RING_CAMERAS', 'import_av2', 'read_ring_rig', 'read_poses',
    'read_vector_map', 'read_ground_height', 'read_ground_field',
    'ego_height', 'lidar_ego_height', 'sensor_timestamps',
    'resample_timestamps'
]

#: The 7 ring cameras, in MapTRv2's order.
RING_CAMERAS = ('ring_front_center', 'ring_front_right', 'ring_front_left',
                'ring_rear_right', 'ring_rear_left', 'ring_side_right',
                'ring_side_left')


def import_av2():
    """The devkit's map class and io module (``ImportError`` with the
    install hint if ``av2`` is missing).

    Returns:
        tuple: ``ArgoverseStaticMap``, ``av2.utils.io``.
    """
    try:
        from av2.map.map_api import ArgoverseStaticMap
        from av2.utils import io as av2_io
    except ImportError as e:
        raise ImportError(
            'Argoverse 2 support needs the av2 devkit: pip install -r '
            f'requirements/optional.txt ({e})') from None
    return ArgoverseStaticMap, av2_io


def _read_feather(path: Path, columns: Sequence[str]):
    _, av2_io = import_av2()
    if not path.is_file():
        raise FileNotFoundError(f'{path}: no such file')
    try:
        table = av2_io.read_feather(path)
    except Exception as e:  # pyarrow raises several kinds on bad files
        raise ValueError(f'{path}: cannot read the feather file '
                         f'({type(e).__name__}: {e})') from None
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise ValueError(f'{path}: lacks the columns {missing}')
    return table


def _quaternion_matrices(table) -> np.ndarray:
    """(N, 4, 4) transforms of a table's qw, qx, qy, qz, tx_m, ty_m, tz_m
    rows (the devkit's SE3 layout)."""
    q = torch.tensor(table[['qw', 'qx', 'qy', 'qz']].to_numpy(np.float64))
    t = torch.tensor(table[['tx_m', 'ty_m', 'tz_m']].to_numpy(np.float64))
    return make_transform(rotation_from_quaternion(q), t).numpy()


def read_ring_rig(log_dir: str,
                  names: Optional[Sequence[str]] = None
                  ) -> Tuple[CameraRig, np.ndarray]:
    """The log's ring cameras at full resolution.

    Args:
        log_dir (str): the log folder.
        names (Sequence[str], optional): the cameras, in this order; all
            must be calibrated. None: every ``ring_*`` camera of
            ``intrinsics.feather``, in its order.

    Returns:
        tuple: ``rig`` (CameraRig: sizes (C, 2) pixels, K (C, 3, 3),
        cam2ego (C, 4, 4) camera (OpenCV axes) to ego, metres) and
        ``distortion`` (C, 3) the radial coefficients k1, k2, k3.
    """
    calibration = Path(log_dir) / 'calibration'
    intrinsics = _read_feather(
        calibration / 'intrinsics.feather',
        ('sensor_name', 'fx_px', 'fy_px', 'cx_px', 'cy_px', 'k1', 'k2',
         'k3', 'width_px', 'height_px'))
    extrinsics = _read_feather(
        calibration / 'egovehicle_SE3_sensor.feather',
        ('sensor_name', 'qw', 'qx', 'qy', 'qz', 'tx_m', 'ty_m', 'tz_m'))
    known = list(intrinsics['sensor_name'])
    if names is None:
        names = [n for n in known if n.startswith('ring_')]
    for table, file in ((intrinsics, 'intrinsics.feather'),
                        (extrinsics, 'egovehicle_SE3_sensor.feather')):
        missing = [n for n in names if n not in set(table['sensor_name'])]
        if missing or not names:
            raise ValueError(f'{calibration / file}: no calibration of the '
                             f'cameras {missing or "ring_*"}')
    rows = intrinsics.set_index('sensor_name').loc[list(names)]
    K = np.zeros((len(names), 3, 3))
    K[:, 0, 0], K[:, 1, 1] = rows['fx_px'], rows['fy_px']
    K[:, 0, 2], K[:, 1, 2] = rows['cx_px'], rows['cy_px']
    K[:, 2, 2] = 1
    sizes = rows[['width_px', 'height_px']].to_numpy(np.int64)
    poses = extrinsics.set_index('sensor_name').loc[list(names)]
    cam2ego = _quaternion_matrices(poses)
    rig = CameraRig(list(names), sizes, K, cam2ego, 'av2-log')
    return rig, rows[['k1', 'k2', 'k3']].to_numpy(np.float64)


def read_poses(log_dir: str) -> Tuple[np.ndarray, np.ndarray]:
    """The log's ego poses, sorted by time.

    Args:
        log_dir (str): the log folder.

    Returns:
        tuple: ``timestamps`` (T,) int64 nanoseconds and ``ego2global``
        (T, 4, 4) ego to city transforms, metres.
    """
    path = Path(log_dir) / 'city_SE3_egovehicle.feather'
    table = _read_feather(path, ('timestamp_ns', 'qw', 'qx', 'qy', 'qz',
                                 'tx_m', 'ty_m', 'tz_m'))
    if not len(table):
        raise ValueError(f'{path}: no poses')
    table = table.sort_values('timestamp_ns')
    return (table['timestamp_ns'].to_numpy(np.int64),
            _quaternion_matrices(table))


def read_vector_map(log_dir: str):
    """The log's vector map (``map/log_map_archive_*.json``).

    Args:
        log_dir (str): the log folder.

    Returns:
        ArgoverseStaticMap: the devkit's map, city frame, 3D.
    """
    ArgoverseStaticMap, _ = import_av2()
    folder = Path(log_dir) / 'map'
    files = sorted(folder.glob('log_map_archive_*.json'))
    if len(files) != 1:
        raise FileNotFoundError(
            f'{folder}: expected one log_map_archive_*.json vector map, '
            f'found {len(files)}')
    try:
        return ArgoverseStaticMap.from_json(files[0])
    except Exception as e:  # JSON errors, KeyError on missing fields
        raise ValueError(f'{files[0]}: cannot read the vector map '
                         f'({type(e).__name__}: {e})') from None


def _ground_raster(log_dir: str):
    """The log's ground-height raster, cells without a height filled with
    the nearest known one, and its devkit ``Sim2`` (city to raster)."""
    import_av2()  # the install hint if the devkit is missing
    from av2.map.map_api import GroundHeightLayer
    folder = Path(log_dir) / 'map'
    try:
        layer = GroundHeightLayer.from_file(folder)
    except Exception as e:  # RuntimeError on missing files, JSON errors
        raise ValueError(f'{folder}: cannot read the ground-height surface '
                         f'({type(e).__name__}: {e})') from None
    array = np.asarray(layer.array, np.float64)
    missing = np.isnan(array)
    if missing.all():
        raise ValueError(f'{folder}: the ground-height raster has no valid '
                         'cell')
    if missing.any():
        index = ndimage.distance_transform_edt(
            missing, return_distances=False, return_indices=True)
        array = array[tuple(index)]
    return array, layer.array_Sim2_city


def read_ground_height(log_dir: str) -> Callable:
    """The log's ground-height surface as a function.

    Args:
        log_dir (str): the log folder.

    Returns:
        callable: ``height(x, y)`` -> z of the ground at city XY (arrays
        of one shape), metres; bilinear between the raster's cells, cells
        without a height filled with the nearest known one.
    """
    array, sim2 = _ground_raster(log_dir)

    def height(x, y):
        xy = np.stack([np.asarray(x, np.float64),
                       np.asarray(y, np.float64)], -1)
        img = sim2.transform_from(xy.reshape(-1, 2)).reshape(xy.shape)
        return ndimage.map_coordinates(
            array, [img[..., 1].ravel(), img[..., 0].ravel()], order=1,
            mode='nearest').reshape(xy.shape[:-1])

    return height


def read_ground_field(log_dir: str) -> HeightField:
    """The log's ground-height surface as a :class:`HeightField` (for ray
    casting): the raster's cells, filled as in :func:`read_ground_height`,
    city frame.

    The devkit's ``Sim2`` maps city XY to raster (column, row) as
    ``s * (R xy + t)``; the rasters are axis aligned (R = I), so cell
    (row i, column j) is centred at city ``(j / s - t_x, i / s - t_y)``.

    Args:
        log_dir (str): the log folder.

    Returns:
        HeightField: heights (H, W) float32, metres; origin ``-t``,
        resolution ``1 / s`` metres per cell.

    Raises:
        ValueError: an unreadable raster, or a rotated ``Sim2``.
    """
    array, sim2 = _ground_raster(log_dir)
    if not np.allclose(np.asarray(sim2.R), np.eye(2), atol=1e-9):
        raise ValueError(f'{Path(log_dir) / "map"}: the ground-height '
                         'raster is rotated against the city frame (Sim2 '
                         f'R = {np.asarray(sim2.R).tolist()}); only axis-'
                         'aligned rasters are supported')
    return HeightField(torch.from_numpy(array.astype(np.float32)),
                       torch.from_numpy(-np.asarray(sim2.t, np.float64)),
                       1.0 / float(sim2.s))


def ego_height(ego2global: np.ndarray, ground: Callable) -> float:
    """How high the ego frame's origin rides above the ground: the median
    over poses of the origin's z minus the ground's under it.

    Args:
        ego2global (ndarray): (T, 4, 4) ego to city poses, metres.
        ground (callable): ``ground(x, y)`` -> z, city frame, metres
            (:func:`read_ground_height`).

    Returns:
        float: metres (about 0.33 for Argoverse 2's rear-axle origin).
    """
    origin = np.asarray(ego2global)[:, :3, 3]
    return float(np.median(origin[:, 2] - ground(origin[:, 0],
                                                 origin[:, 1])))


def lidar_ego_height(log_dir: str, max_sweeps: int = 10,
                     ring: Tuple[float, float] = (1.5, 4.0),
                     bin_size: float = 0.02) -> Optional[float]:
    """How high the ego frame's origin rides above the ground, from the
    log's own LiDAR (no map): in each of up to ``max_sweeps`` sweeps
    spread over the log, the densest height (``bin_size`` bins, within
    3 m of the origin's) of the returns ``ring`` metres away from the
    origin in x-y, where the road beside the car dominates; the median
    over the sweeps, negated. The nearest ring the sensors see: on the
    fixture log 0.33 m (the map's ground raster under the poses: 0.318 m),
    where 2 to 6 m read 0.38 m and 3 to 10 m 0.42 m, the road falling
    away from its crown.

    Args:
        log_dir (str): the log folder (``sensors/lidar/*.feather``, points
            in the ego frame, metres).
        max_sweeps (int): sweeps read at most.
        ring (tuple): the returns' horizontal distance from the origin,
            metres.
        bin_size (float): the height histogram's bin, metres.

    Returns:
        float or None: metres (about 0.33 for Argoverse 2's rear-axle
        origin); None where the log has no sweeps, or only sweep files
        without returns (a replay written as a sensor log).

    Raises:
        ValueError: a sweep without x, y, z columns or without returns in
            the ring (naming the file).
    """
    folder = Path(log_dir) / 'sensors' / 'lidar'
    stamps = sensor_timestamps(str(folder), '.feather')
    if not len(stamps):
        return None
    picked = stamps[np.unique(np.linspace(0, len(stamps) - 1,
                                          max_sweeps).round().astype(int))]
    edges = np.arange(-3.0, 3.0 + bin_size, bin_size)
    grounds = []
    for stamp in picked:
        path = folder / f'{stamp}.feather'
        points = _read_feather(path, ('x', 'y', 'z'))[
            ['x', 'y', 'z']].to_numpy(np.float64)
        if not len(points):  # a sweep file that marks a frame only
            continue
        distance = np.hypot(points[:, 0], points[:, 1])
        z = points[(distance >= ring[0]) & (distance <= ring[1]), 2]
        counts, _ = np.histogram(z, edges)
        if not counts.sum():
            raise ValueError(f'{path}: no LiDAR returns {ring[0]} to '
                             f'{ring[1]} m from the ego origin within 3 m '
                             'of its height')
        grounds.append(edges[counts.argmax()] + bin_size / 2)
    return float(-np.median(grounds)) if grounds else None


def sensor_timestamps(folder: str, suffix: str) -> np.ndarray:
    """Sorted timestamps of a sensor's files ``<timestamp_ns><suffix>``.

    Args:
        folder (str): e.g. ``<log>/sensors/lidar``.
        suffix (str): e.g. ``'.feather'`` or ``'.jpg'``.

    Returns:
        ndarray: (N,) int64 nanoseconds (empty if there is no such
        folder).
    """
    folder = Path(folder)
    if not folder.is_dir():
        return np.zeros(0, np.int64)
    stamps = []
    for path in folder.glob(f'*{suffix}'):
        stem = path.name[:-len(suffix)]
        if stem.isdigit():
            stamps.append(int(stem))
    return np.array(sorted(stamps), np.int64)


def resample_timestamps(timestamps: np.ndarray, rate: float) -> np.ndarray:
    """The timestamps nearest a regular clock (at or after each tick).

    Args:
        timestamps (ndarray): (T,) sorted int64 nanoseconds.
        rate (float): ticks per second, Hz.

    Returns:
        ndarray: (T',) the picked timestamps, unique, sorted.
    """
    wanted = np.arange(timestamps[0], timestamps[-1], 1e9 / rate)
    index = np.searchsorted(timestamps, wanted).clip(0, len(timestamps) - 1)
    return timestamps[np.unique(index)]
