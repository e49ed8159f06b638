"""World elements in a frame's ego frame (the GT within the range, what
the annotator may see near the ego), and the instance id limit."""
import numpy as np
import pytest

from projects.maprf.data_preparation.converters import (CAMERA_REACH,
                                                        WorldElement,
                                                        check_instance_ids,
                                                        frame_elements,
                                                        nearby_elements)
from projects.maprf.structures import MAX_INSTANCE

RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def test_pieces_in_the_ego_frame():
    pose = np.eye(4)
    pose[:3, 3] = [100.0, 50.0, 2.0]  # ego at (100, 50, 2), heading +x
    line = np.array([[60.0, 51.0, 2.5], [160.0, 51.0, 2.5]])  # crosses
    far = np.array([[100.0, 90.0, 0.0], [110.0, 90.0, 0.0]])  # y out
    elements = [WorldElement(4, 0, line), WorldElement(5, 2, far)]
    pieces = frame_elements(elements, pose, RANGE)
    assert len(pieces) == 1
    instance_id, label, points = pieces[0]
    assert (instance_id, label) == (4, 0)
    np.testing.assert_allclose(points[[0, -1]], [[-30, 1, 0.5],
                                                 [30, 1, 0.5]])


def test_nearby_elements_ignore_the_perception_range():
    pose = np.eye(4)
    pose[:3, 3] = [100.0, 50.0, 2.0]
    side = np.array([[100.0, 90.0, 0.0], [110.0, 90.0, 0.0]])  # y = 40
    long = np.array([[0.0, 51.0, 2.5], [300.0, 51.0, 2.5]])
    far = np.array([[100.0, 200.0, 0.0], [110.0, 200.0, 0.0]])  # y = 150
    elements = [WorldElement(5, 2, side), WorldElement(4, 0, long),
                WorldElement(6, 1, far)]
    assert [p[0] for p in frame_elements(elements, pose, RANGE)] == [4]
    pieces = nearby_elements(elements, pose, 60.0)
    assert [p[0] for p in pieces] == [5, 4]
    reach = 60.0 + CAMERA_REACH
    np.testing.assert_allclose(pieces[1][2][[0, -1], 0], [-reach, reach])
    np.testing.assert_allclose(pieces[0][2][:, 1], 40.0)


def test_instance_ids_fit_16_bits():
    ok = [WorldElement(MAX_INSTANCE, 0, np.zeros((2, 3)))]
    check_instance_ids(ok, 'scene a')
    with pytest.raises(ValueError, match='scene b: more than 65535'):
        check_instance_ids([WorldElement(MAX_INSTANCE + 1, 0,
                                         np.zeros((2, 3)))], 'scene b')
