"""The Argoverse 2 replay written as an Argoverse 2 sensor log, so that the
real-data path (:func:`.converter.convert_av2`, ``tools/create_data.py
av2``) runs end to end on it, images included, without licensed images.

``<root>/<split>/<log id>/`` (the sensor dataset's layout) holds:

- ``sensors/cameras/<camera>/<timestamp_ns>.jpg``: the 7 ring cameras'
  rendered images at every replay frame (10 Hz, the poses' timestamps);
- ``sensors/lidar/<timestamp_ns>.feather``: a sweep file per frame with
  the devkit's columns and no returns (no LiDAR is simulated; the files
  mark the frames, as the real sweeps do);
- ``calibration/intrinsics.feather``: the cameras at the rendered image
  size, pinhole (k1 = k2 = k3 = 0), and
  ``calibration/egovehicle_SE3_sensor.feather``: their poses;
- ``city_SE3_egovehicle.feather`` and ``map/``: the log's own, copied
  (for a log without poses, the replay's drive through its lanes,
  :func:`.replay.replay_poses`, written with the devkit's columns).

A log is written into ``<split>/.<log id>.partial/`` and renamed when
complete (:func:`..converters.scene_folder`); a log written before is
replaced.
"""
import os
import os.path as osp
import shutil

import numpy as np

from ...utils import check_path_name
from ..converters import CameraRig, scene_folder, write_jpeg
from ..synthetic.generator import JPEG_QUALITY
from ..synthetic.renderer import Renderer
from ..synthetic.scene import WorldSettings
from .log_reader import RING_CAMERAS, import_av2
from .replay import load_av2_log

__all__ = ['write_replay_log']


def _write_calibration(folder: str, rig: CameraRig) -> None:
    """The rig's ``intrinsics.feather`` and ``egovehicle_SE3_sensor.
    feather`` (the devkit's columns)."""
    import_av2()  # pandas and the devkit's geometry come with it
    import pandas as pd
    from av2.geometry.geometry import mat_to_quat
    os.makedirs(osp.join(folder, 'calibration'))
    quat = mat_to_quat(rig.cam2ego[:, :3, :3])  # (C, 4) w, x, y, z
    pd.DataFrame(dict(
        sensor_name=rig.names, fx_px=rig.K[:, 0, 0], fy_px=rig.K[:, 1, 1],
        cx_px=rig.K[:, 0, 2], cy_px=rig.K[:, 1, 2], k1=0.0, k2=0.0, k3=0.0,
        height_px=rig.sizes[:, 1].astype(np.uint16),
        width_px=rig.sizes[:, 0].astype(np.uint16))).to_feather(
            osp.join(folder, 'calibration', 'intrinsics.feather'))
    pd.DataFrame(dict(
        sensor_name=rig.names, qw=quat[:, 0], qx=quat[:, 1], qy=quat[:, 2],
        qz=quat[:, 3], tx_m=rig.cam2ego[:, 0, 3], ty_m=rig.cam2ego[:, 1, 3],
        tz_m=rig.cam2ego[:, 2, 3])).to_feather(
            osp.join(folder, 'calibration', 'egovehicle_SE3_sensor.feather'))


def _write_poses(path: str, timestamps_ns: np.ndarray,
                 ego2global: np.ndarray) -> None:
    """``city_SE3_egovehicle.feather`` of poses (the devkit's columns)."""
    import_av2()
    import pandas as pd
    from av2.geometry.geometry import mat_to_quat
    quat = mat_to_quat(ego2global[:, :3, :3])  # (T, 4) w, x, y, z
    pd.DataFrame(dict(
        timestamp_ns=timestamps_ns.astype(np.int64), qw=quat[:, 0],
        qx=quat[:, 1], qy=quat[:, 2], qz=quat[:, 3],
        tx_m=ego2global[:, 0, 3], ty_m=ego2global[:, 1, 3],
        tz_m=ego2global[:, 2, 3])).to_feather(path)


def _write_sweep(path: str) -> None:
    """A LiDAR sweep file without returns (the devkit's columns)."""
    import_av2()
    import pandas as pd
    pd.DataFrame(dict(
        x=np.zeros(0, np.float16), y=np.zeros(0, np.float16),
        z=np.zeros(0, np.float16), intensity=np.zeros(0, np.uint8),
        laser_number=np.zeros(0, np.uint8),
        offset_ns=np.zeros(0, np.int32))).to_feather(path)


def write_replay_log(log_dir: str, root: str, split: str,
                     settings: WorldSettings, seed: int = 0) -> str:
    """Renders one Argoverse 2 log and writes it as a sensor log.

    Args:
        log_dir (str): the log folder (``map/``, optionally
            ``city_SE3_egovehicle.feather`` and ``calibration/``).
        root (str): the sensor dataset root to write into.
        split (str): its split folder, e.g. ``'val'``.
        settings (WorldSettings): image scale, rig (for logs without
            calibration; it must have the ring cameras), raster resolution.
        seed (int): texture and sensor-noise seed.

    Returns:
        str: the written log folder, ``<root>/<split>/<log id>``.

    Raises:
        ValueError: a rig without the 7 ring cameras, or a split or log id
            that is not a safe file name.
    """
    log_id = check_path_name(osp.basename(osp.normpath(log_dir)),
                             f'{log_dir}: log id')
    check_path_name(split, 'split folder')
    replay = load_av2_log(log_dir, settings, seed)
    missing = [n for n in RING_CAMERAS if n not in replay.rig.names]
    if missing:
        raise ValueError(f'{log_dir}: an Argoverse 2 sensor log needs the '
                         f'ring cameras; the rig lacks {missing} (use '
                         "--rig av2)")
    renderer = Renderer(replay.world, replay.rig)
    with scene_folder(root, split, log_id) as folder:
        _write_calibration(folder, replay.rig)
        poses = osp.join(log_dir, 'city_SE3_egovehicle.feather')
        if osp.isfile(poses):
            shutil.copyfile(poses, osp.join(folder, osp.basename(poses)))
        else:
            _write_poses(osp.join(folder, osp.basename(poses)),
                         replay.timestamps_ns, replay.ego2global)
        shutil.copytree(osp.join(log_dir, 'map'), osp.join(folder, 'map'))
        cameras = [osp.join(folder, 'sensors', 'cameras', name)
                   for name in replay.rig.names]
        lidar = osp.join(folder, 'sensors', 'lidar')
        for path in cameras + [lidar]:
            os.makedirs(path)
        for f, (pose, stamp) in enumerate(zip(replay.ego2global,
                                              replay.timestamps_ns)):
            images, _ = renderer.render(pose, seed * 1000 + f)
            for camera, image in zip(cameras, images):
                write_jpeg(osp.join(camera, f'{stamp}.jpg'), image,
                           JPEG_QUALITY)
            _write_sweep(osp.join(lidar, f'{stamp}.feather'))
    return osp.join(root, split, log_id)
