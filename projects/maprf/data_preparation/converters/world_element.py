"""The map elements a scene's map gives (synthetic world, Argoverse 2 map,
nuScenes map expansion), in the world frame with scene-wide instance ids,
and their pieces in one frame's ego frame: the GT of that frame (clipped
to the perception range) and what its 2D labels are drawn from (every
element near the ego, whatever the perception range: an annotator labels
what is visible)."""
from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from ...structures import MAX_INSTANCE, clip_polyline

__all__ = ['MIN_PIECE', 'CAMERA_REACH', 'WorldElement',
           'check_instance_ids', 'frame_elements', 'nearby_elements']

#: Shorter GT pieces (XY) are dropped, metres.
MIN_PIECE = 0.5
#: The farthest a camera sits from the ego origin (XY), metres.
CAMERA_REACH = 5.0


@dataclass
class WorldElement:
    """A map element of a scene, before clipping to any frame's range.

    Attributes:
        instance_id (int): unique within the scene, >= 1.
        label (int): class id (0 divider, 1 ped_crossing, 2 boundary).
        points (ndarray): (V, 3) world frame, metres; closed rings repeat
            their first point last.
    """

    instance_id: int
    label: int
    points: np.ndarray


def check_instance_ids(elements: Sequence[WorldElement], where: str) -> None:
    """Raises if an instance id does not fit the 16-bit instance masks.

    Args:
        elements (Sequence[WorldElement]): a scene's elements.
        where (str): the scene (or log), named in the error.

    Raises:
        ValueError: an id above :data:`MAX_INSTANCE`.
    """
    if max((e.instance_id for e in elements), default=0) > MAX_INSTANCE:
        raise ValueError(f'{where}: more than {MAX_INSTANCE} map elements; '
                         'instance masks are 16-bit PNGs')


def _ego_pieces(elements, ego2global, box, min_length):
    """The elements' pieces inside an XY box of the ego frame."""
    world2ego = np.linalg.inv(ego2global)
    out = []
    for element in elements:
        points = element.points @ world2ego[:3, :3].T + world2ego[:3, 3]
        for piece in clip_polyline(points, box, min_length):
            out.append((element.instance_id, element.label, piece))
    return out


def frame_elements(elements: Sequence[WorldElement], ego2global: np.ndarray,
                   pc_range: Sequence[float]) -> List[tuple]:
    """A scene's map elements in one frame's ego frame, clipped to the
    perception range in XY (the frame's GT).

    Args:
        elements (Sequence[WorldElement]): the scene's elements, world
            frame.
        ego2global (ndarray): (4, 4) the frame's pose, ego to world.
        pc_range (Sequence[float]): x_min, y_min, z_min, x_max, y_max,
            z_max, ego frame, metres (z is not clipped).

    Returns:
        list[tuple]: (instance id, class id, points (V, 3) ego frame,
        metres) per piece; an element cut by the range gives several pieces
        with its id, pieces under :data:`MIN_PIECE` are dropped.
    """
    box = (pc_range[0], pc_range[1], pc_range[3], pc_range[4])
    return _ego_pieces(elements, ego2global, box, MIN_PIECE)


def nearby_elements(elements: Sequence[WorldElement],
                    ego2global: np.ndarray, distance: float) -> List[tuple]:
    """A scene's map elements in one frame's ego frame that a camera may
    see within ``distance``: their pieces inside the XY square of half
    side ``distance + CAMERA_REACH`` around the ego (what the frame's 2D
    labels are drawn from; :func:`project_labels` cuts each camera's at
    ``distance``).

    Args:
        elements (Sequence[WorldElement]): the scene's elements, world
            frame.
        ego2global (ndarray): (4, 4) the frame's pose, ego to world.
        distance (float): the annotator's distance, metres.

    Returns:
        list[tuple]: (instance id, class id, points (V, 3) ego frame,
        metres) per piece.
    """
    reach = distance + CAMERA_REACH
    return _ego_pieces(elements, ego2global, (-reach, -reach, reach, reach),
                       0.0)
