"""Argoverse 2: reading sensor logs with the official devkit, GT map
elements from the vector map (after MapTRv2's converter) and conversion
into a MapRF data root (see docs/datasets.md)."""
from .converter import AV2Settings, convert_av2, write_log
from .frames import AV2Frame, AV2Log, read_log
from .log_reader import (RING_CAMERAS, import_av2, read_poses, read_ring_rig,
                         read_vector_map, resample_timestamps,
                         sensor_timestamps)
from .map_extractor import (log_map_elements, map_boundaries, map_crossings,
                            map_dividers, overlap_groups)
from .splits import find_logs, load_split_file

__all__ = [
    'AV2Settings', 'convert_av2', 'write_log', 'AV2Frame', 'AV2Log',
    'read_log', 'RING_CAMERAS', 'import_av2', 'read_poses', 'read_ring_rig',
    'read_vector_map', 'resample_timestamps', 'sensor_timestamps',
    'log_map_elements', 'map_boundaries', 'map_crossings', 'map_dividers',
    'overlap_groups', 'find_logs', 'load_split_file'
]
