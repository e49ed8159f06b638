"""Camera and 3D geometry: the one home of all camera geometry.

SE(3) transforms and rotations, pinhole projection and pixel rays (OpenCV
camera frame, pixel-centre intrinsics), and ray intersections with planes,
boxes and raster height fields; the angle two viewpoints give a line.
"""
from .camera import (pixel_rays, project_points, rays_from_pixels,
                     scale_intrinsics)
from .height_field import HeightField, intersect_rays_height_field
from .intersection import intersect_rays_boxes, intersect_rays_plane
from .parallax import segment_plane_angles
from .transforms import (invert_transform, make_transform,
                         rotation_from_euler, rotation_from_quaternion,
                         transform_points)

__all__ = [
    'make_transform', 'invert_transform', 'transform_points',
    'rotation_from_euler', 'rotation_from_quaternion', 'project_points',
    'rays_from_pixels', 'pixel_rays', 'scale_intrinsics',
    'intersect_rays_plane', 'intersect_rays_boxes', 'HeightField',
    'intersect_rays_height_field', 'segment_plane_angles'
]
