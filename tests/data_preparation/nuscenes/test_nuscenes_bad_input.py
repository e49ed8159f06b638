"""Bad nuScenes input stops the conversion with an error that names the
file, and leaves nothing behind: a missing camera (image or keyframe
record), a missing or corrupt map expansion, a corrupt table, a missing
LiDAR sweep, a scene name or a location that cannot be a file name."""
import json
import os
import os.path as osp

import pytest
from nuscenes_layout import linked_copy

from projects.maprf.data_preparation.nuscenes import (NuScenesSettings,
                                                      convert_nuscenes)

pytest.importorskip('nuscenes')

EXPANSION = osp.join('maps', 'expansion', 'singapore-onenorth.json')
BACK_LEFT = osp.join('samples', 'CAM_BACK_LEFT')


def _convert(root, out, **kwargs):
    convert_nuscenes(root, 'v1.0-mini', out,
                     NuScenesSettings(**dict(dict(image_scale=0.1),
                                             **kwargs)),
                     progress=False)


def _nothing_written(out):
    assert not osp.exists(out) or os.listdir(out) == []


def test_missing_camera_image(nuscenes_root, tmp_path):
    image = os.listdir(osp.join(nuscenes_root['root'], BACK_LEFT))[0]
    root = linked_copy(nuscenes_root['root'], tmp_path / 'root',
                       [osp.join(BACK_LEFT, image)])
    out = str(tmp_path / 'out')
    with pytest.raises(FileNotFoundError, match='camera image') as info:
        _convert(root, out)
    assert osp.join(root, BACK_LEFT, image) in str(info.value)
    _nothing_written(out)
    _convert(root, out, images=False)  # without images it converts
    assert osp.isfile(osp.join(out, 'infos', 'train.json'))


def test_missing_camera_record(nuscenes_root, tmp_path):
    table = osp.join('v1.0-mini', 'sample_data.json')
    root = linked_copy(nuscenes_root['root'], tmp_path / 'root', [table])
    with open(osp.join(nuscenes_root['root'], table)) as f:
        records = [r for r in json.load(f)
                   if '__CAM_BACK__' not in r['filename']]
    with open(osp.join(root, table), 'w') as f:
        json.dump(records, f)
    out = str(tmp_path / 'out')
    with pytest.raises(ValueError, match="CAM_BACK'") as info:
        _convert(root, out)
    assert osp.join(root, table) in str(info.value)
    _nothing_written(out)


def test_missing_and_corrupt_map_expansion(nuscenes_root, tmp_path):
    root = linked_copy(nuscenes_root['root'], tmp_path / 'root',
                       [EXPANSION])
    out = str(tmp_path / 'out')
    with pytest.raises(FileNotFoundError, match='map expansion') as info:
        _convert(root, out)
    assert osp.join(root, EXPANSION) in str(info.value)
    _nothing_written(out)
    with open(osp.join(root, EXPANSION), 'w') as f:
        f.write('{"node": [')
    with pytest.raises(ValueError,
                       match='map expansion.*not valid JSON') as info:
        _convert(root, out)
    assert osp.join(root, EXPANSION) in str(info.value)
    with open(osp.join(root, EXPANSION), 'w') as f:
        json.dump(dict(node=[], line=[], polygon=[]), f)
    with pytest.raises(ValueError, match='needs the layers'):
        _convert(root, out)
    _nothing_written(out)


def test_corrupt_table(nuscenes_root, tmp_path):
    table = osp.join('v1.0-mini', 'ego_pose.json')
    root = linked_copy(nuscenes_root['root'], tmp_path / 'root', [table])
    with open(osp.join(nuscenes_root['root'], table)) as f:
        text = f.read()
    with open(osp.join(root, table), 'w') as f:
        f.write(text[:len(text) // 2])
    out = str(tmp_path / 'out')
    with pytest.raises(ValueError,
                       match='nuScenes table.*not valid JSON') as info:
        _convert(root, out)
    assert osp.join(root, table) in str(info.value)
    os.remove(osp.join(root, table))
    with pytest.raises(FileNotFoundError, match='table not found'):
        _convert(root, out)
    _nothing_written(out)


def test_missing_lidar_sweep(nuscenes_root, tmp_path):
    lidar = osp.join('samples', 'LIDAR_TOP')
    sweep = os.listdir(osp.join(nuscenes_root['root'], lidar))[0]
    root = linked_copy(nuscenes_root['root'], tmp_path / 'root',
                       [osp.join(lidar, sweep)])
    out = str(tmp_path / 'out')
    with pytest.raises(FileNotFoundError, match='LiDAR sweep') as info:
        _convert(root, out, images=False)
    assert osp.join(root, lidar, sweep) in str(info.value)
    _nothing_written(out)


@pytest.mark.parametrize('table, field, bad', [
    ('scene', 'name', '../../evil'),
    ('scene', 'name', 'a/b'),
    ('log', 'location', '../../../etc/passwd'),
])
def test_names_that_are_not_file_names(nuscenes_root, tmp_path, table,
                                       field, bad):
    path = osp.join('v1.0-mini', f'{table}.json')
    root = linked_copy(nuscenes_root['root'], tmp_path / 'root', [path])
    with open(osp.join(nuscenes_root['root'], path)) as f:
        records = json.load(f)
    records[0][field] = bad
    with open(osp.join(root, path), 'w') as f:
        json.dump(records, f)
    out = str(tmp_path / 'out')
    with pytest.raises(ValueError, match='cannot be a file name') as info:
        _convert(root, out, images=False)
    assert osp.join(root, path) in str(info.value)
    assert repr(bad) in str(info.value)
    _nothing_written(out)
    assert sorted(os.listdir(tmp_path)) == ['root']
