"""Argoverse 2: reading sensor logs with the official devkit, GT map
elements from the vector map (after MapTRv2's converter), conversion into
a MapRF data root, and the replay of a log through the synthetic renderer,
as a data root or as an Argoverse 2 sensor log (see docs/datasets.md)."""
from .converter import AV2Settings, convert_av2, write_log
from .frames import AV2Frame, AV2Log, read_log
from .log_reader import (RING_CAMERAS, ego_height, import_av2,
                         lidar_ego_height, read_ground_field,
                         read_ground_height, read_poses, read_ring_rig,
                         read_vector_map, resample_timestamps,
                         sensor_timestamps)
from .map_extractor import (log_map_elements, map_boundaries, map_crossings,
                            map_dividers, overlap_groups)
from .replay import ReplayLog, create_replay, load_av2_log
from .replay_log import write_replay_log
from .splits import find_logs

__all__ = [
    'AV2Settings', 'convert_av2', 'write_log', 'AV2Frame', 'AV2Log',
    'read_log', 'RING_CAMERAS', 'ego_height', 'lidar_ego_height',
    'import_av2',
    'read_ground_field', 'read_ground_height', 'read_poses', 'read_ring_rig',
    'read_vector_map', 'resample_timestamps', 'sensor_timestamps',
    'log_map_elements',
    'map_boundaries', 'map_crossings', 'map_dividers', 'overlap_groups',
    'ReplayLog', 'create_replay', 'load_av2_log', 'write_replay_log',
    'find_logs'
]
