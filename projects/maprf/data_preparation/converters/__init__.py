"""The kit every data-root writer shares (the synthetic generator, the
Argoverse 2 and nuScenes converters and the Argoverse 2 replay): camera
rigs, map elements and their per-frame pieces, 2D-label projection and
what the ground hides from it, the
atomic scene folder, frame writing, split assembly and the settings
checks. It imports none of those writers."""
from .camera_rig import BUILTIN_RIGS, CameraRig, load_rig, scale_rig
from .frame_writer import write_frame, write_frame_labels, write_png
from .ground_occlusion import ground_distances, occlusion_rig
from .images import place_image, write_jpeg
from .label_projection import project_labels
from .scene_folder import scene_folder
from .settings import (META_KEYS, check_common_settings, check_settings,
                       record_meta, write_meta)
from .split_assembly import (assemble_split, gt_part_path, neighbour_frames,
                             read_scene_frames, scene_done,
                             write_scene_files)
from .split_file import load_split_file
from .world_element import (CAMERA_REACH, MIN_PIECE, WorldElement,
                            check_instance_ids, frame_elements,
                            nearby_elements)

__all__ = [
    'BUILTIN_RIGS', 'CameraRig', 'load_rig', 'scale_rig', 'write_frame',
    'write_frame_labels', 'write_png', 'ground_distances', 'occlusion_rig',
    'place_image', 'write_jpeg',
    'project_labels', 'scene_folder', 'META_KEYS', 'check_common_settings',
    'check_settings', 'write_meta', 'record_meta', 'assemble_split',
    'gt_part_path', 'neighbour_frames', 'read_scene_frames', 'scene_done',
    'write_scene_files', 'load_split_file', 'MIN_PIECE', 'CAMERA_REACH',
    'WorldElement', 'check_instance_ids', 'frame_elements',
    'nearby_elements'
]
