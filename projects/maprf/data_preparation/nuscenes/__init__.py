"""nuScenes: reading the tables and LiDAR sweeps, GT map elements from the
map expansion (after MapTR's converter) with heights from the LiDAR, and
conversion into a MapRF data root (see docs/datasets.md)."""
from .converter import (FramePieces, NuScenesSettings, convert_nuscenes,
                        frame_pieces, write_scene)
from .lidar_heights import (EGO_BOX, SOURCES, GroundHeights,
                            fit_ground_plane, load_sweep, sweep_points)
from .map_expansion import (MapExpansion, expansion_path, load_map_expansion,
                            scene_map_elements, scene_region)
from .scenes import CAMERAS, LIDAR, NuScenesFrame, NuScenesScene, read_scene
from .splits import VERSIONS, find_scenes, original_split
from .tables import NuScenesTables, pose_matrix, read_table, read_tables

__all__ = [
    'FramePieces', 'NuScenesSettings', 'convert_nuscenes', 'frame_pieces',
    'write_scene', 'EGO_BOX',
    'SOURCES', 'GroundHeights', 'fit_ground_plane', 'load_sweep',
    'sweep_points', 'MapExpansion', 'expansion_path', 'load_map_expansion',
    'scene_map_elements', 'scene_region', 'CAMERAS', 'LIDAR',
    'NuScenesFrame', 'NuScenesScene', 'read_scene', 'VERSIONS',
    'find_scenes', 'original_split', 'NuScenesTables', 'pose_matrix',
    'read_table', 'read_tables'
]
