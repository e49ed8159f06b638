"""The info file's frame and camera entries: built in one place, checked
with errors that name the file, the frame and the missing keys."""
import numpy as np
import pytest

from projects.maprf.datasets.info_schema import (CAMERA_KEYS, FRAME_KEYS,
                                                 camera_entry, check_frame,
                                                 frame_entry, frame_token,
                                                 label_geometry)

K = np.array([[50.0, 0, 31.5], [0, 50.0, 17.5], [0, 0, 1]])
LABEL_K = np.array([[150.0, 0, 95.5], [0, 150.0, 53.5], [0, 0, 1]])


def _frame():
    cams = [camera_entry('val', frame_token('scene-0061', 7), name, (64, 36),
                         K, np.eye(4), (192, 108), LABEL_K)
            for name in ('CAM_FRONT', 'CAM_BACK')]
    return frame_entry('scene-0061', 7, np.float64(3.5), np.eye(4), cams,
                       {'-2.0': 3, '2.0': None})


def test_entries_as_the_info_file_stores_them():
    frame = _frame()
    assert list(frame) == list(FRAME_KEYS)
    assert frame['token'] == 'scene-0061/007'
    assert frame['neighbours'] == {'-2.0': 'scene-0061/003', '2.0': None}
    assert type(frame['timestamp']) is float
    cam = frame['cams'][0]
    assert list(cam) == ['name', 'image', 'semantic', 'instance', 'width',
                         'height', 'K', 'cam2ego', 'label_width',
                         'label_height', 'label_K']
    assert set(CAMERA_KEYS) <= set(cam)
    assert cam['image'] == 'val/scene-0061/007/CAM_FRONT.jpg'
    assert cam['semantic'] == 'val/scene-0061/007/CAM_FRONT_semantic.png'
    assert cam['instance'] == 'val/scene-0061/007/CAM_FRONT_instance.png'
    assert (cam['width'], cam['height']) == (64, 36)
    assert cam['K'][0] == [50.0, 0.0, 31.5] and type(cam['K']) is list
    assert (cam['label_width'], cam['label_height']) == (192, 108)
    check_frame(frame, 'infos/val.json')


def test_label_geometry_and_older_info_files():
    cam = _frame()['cams'][0]
    label_K, size = label_geometry(cam)
    assert size == (192, 108) and np.array_equal(label_K, LABEL_K)
    for key in ('label_width', 'label_height', 'label_K'):
        del cam[key]  # an info file written before labels had their size
    label_K, size = label_geometry(cam)
    assert size == (64, 36) and np.array_equal(label_K, K)
    del cam['width'], cam['height']
    assert label_geometry(cam)[1] is None


@pytest.mark.parametrize('drop', FRAME_KEYS)
def test_a_frame_without_a_key(drop):
    frame = _frame()
    del frame[drop]
    with pytest.raises(ValueError, match=f"lacks \\['{drop}'\\]") as info:
        check_frame(frame, 'data/infos/val.json')
    message = str(info.value)
    assert message.startswith('data/infos/val.json: frame ')
    assert ('scene-0061/007' in message) == (drop != 'token')


@pytest.mark.parametrize('drop', CAMERA_KEYS)
def test_a_camera_without_a_key(drop):
    frame = _frame()
    del frame['cams'][1][drop]
    with pytest.raises(ValueError, match=f"lacks \\['{drop}'\\]") as info:
        check_frame(frame, 'infos/val.json')
    assert 'frame scene-0061/007, camera ' in str(info.value)
    assert ('CAM_BACK' in str(info.value)) == (drop != 'name')


def test_entries_of_the_wrong_type():
    with pytest.raises(ValueError, match='infos/val.json: frame'):
        check_frame(['not', 'a', 'frame'], 'infos/val.json')
    frame = _frame()
    frame['cams'] = {'CAM_FRONT': {}}
    with pytest.raises(ValueError, match='cams must be a list'):
        check_frame(frame, 'infos/val.json')
    frame['cams'] = ['CAM_FRONT']
    with pytest.raises(ValueError, match='camera 0 lacks'):
        check_frame(frame, 'infos/val.json')
