"""GT map elements of the real AV2 fixture map, and the log readers' errors
on bad input (each names the file)."""
import os
import os.path as osp
import shutil

import numpy as np
import pytest
import shapely

pytest.importorskip('av2')

from projects.maprf.data_preparation.av2 import (RING_CAMERAS,  # noqa: E402
                                                 log_map_elements,
                                                 map_dividers, overlap_groups,
                                                 read_poses, read_ring_rig,
                                                 read_vector_map)


@pytest.fixture(scope='module')
def avm(av2_log):
    return read_vector_map(av2_log)


def test_elements_of_the_real_map(avm):
    elements = log_map_elements(avm)
    labels = np.array([e.label for e in elements])
    counts = np.bincount(labels, minlength=3)
    # 86 painted boundary pieces merge into a few tens of dividers; the 11
    # crossings do not overlap; the drivable area has a few rings
    assert 10 <= counts[0] <= 60
    assert counts[1] == len(avm.vector_pedestrian_crossings) == 11
    assert 1 <= counts[2] <= 30
    assert [e.instance_id for e in elements] == list(
        range(1, len(elements) + 1))
    for e in elements:
        assert e.points.shape[1] == 3 and np.isfinite(e.points).all()
        # the map's own heights (Pittsburgh, about 60 to 80 m)
        assert 50 < e.points[:, 2].min() and e.points[:, 2].max() < 90
        if e.label == 1:  # closed, counter-clockwise rings
            assert np.allclose(e.points[0], e.points[-1])
            assert shapely.LinearRing(e.points[:, :2]).is_ccw


def test_dividers_are_painted_boundaries_only(avm):
    painted, unpainted = set(), set()
    for lane in avm.vector_lane_segments.values():
        for line, mark in ((lane.left_lane_boundary, lane.left_mark_type),
                           (lane.right_lane_boundary, lane.right_mark_type)):
            keys = {tuple(p) for p in np.round(line.xyz[:, :2], 2)}
            (unpainted if mark.value == 'NONE' else painted).update(keys)
    vertices = {tuple(p) for d in map_dividers(avm)
                for p in np.round(d[:, :2], 2)}
    assert vertices <= painted
    assert len(unpainted - painted) > 50  # there are unpainted boundaries
    assert not vertices & (unpainted - painted)


def test_boundaries_outline_the_drivable_area(avm):
    areas = shapely.union_all([shapely.Polygon(a.xyz[:, :2]).buffer(0)
                               for a in avm.vector_drivable_areas.values()])
    rings = [e.points for e in log_map_elements(avm) if e.label == 2]
    outline = shapely.union_all([shapely.LineString(r[:, :2])
                                 for r in rings])
    assert abs(outline.length - areas.boundary.length) < 1.0
    assert outline.hausdorff_distance(areas.boundary) < 0.05


def test_overlap_groups():
    square = shapely.box(0, 0, 4, 2)
    shifted = shapely.box(3, 0, 7, 2)
    far = shapely.box(20, 0, 24, 2)
    axes = np.array([[1.0, 0], [1.0, 0], [1.0, 0], [0, 1.0]])
    groups = overlap_groups([square, shifted, far, shifted], axes, 8.1)
    assert sorted(map(sorted, groups)) == [[0, 1], [2], [3]]


def test_bad_input_names_the_file(av2_log, tmp_path):
    log = str(tmp_path / 'log')
    shutil.copytree(av2_log, log,
                    ignore=shutil.ignore_patterns('sensors'))
    rig, distortion = read_ring_rig(log, RING_CAMERAS)
    assert rig.names == list(RING_CAMERAS) and distortion.shape == (7, 3)
    assert tuple(rig.sizes[0]) == (1550, 2048)  # portrait front centre
    stamps, poses = read_poses(log)
    assert len(stamps) == 2706 and np.allclose(poses[:, 3], [0, 0, 0, 1])

    import pyarrow.feather as feather
    intrinsics = osp.join(log, 'calibration', 'intrinsics.feather')
    table = feather.read_table(intrinsics)
    names = table.column('sensor_name').to_pylist()
    keep = [i for i, n in enumerate(names) if n != 'ring_side_left']
    feather.write_feather(table.take(keep), intrinsics)
    with pytest.raises(ValueError, match='ring_side_left') as info:
        read_ring_rig(log, RING_CAMERAS)
    assert intrinsics in str(info.value)

    poses_file = osp.join(log, 'city_SE3_egovehicle.feather')
    with open(poses_file, 'wb') as f:
        f.write(b'ARROW1 but truncated')
    with pytest.raises(ValueError, match='cannot read') as info:
        read_poses(log)
    assert poses_file in str(info.value)

    map_file = [f for f in os.listdir(osp.join(log, 'map'))
                if f.startswith('log_map_archive_')][0]
    map_file = osp.join(log, 'map', map_file)
    with open(map_file, 'r+') as f:
        f.truncate(1000)
    with pytest.raises(ValueError, match='cannot read the vector map') as i:
        read_vector_map(log)
    assert map_file in str(i.value)
    os.remove(map_file)
    with pytest.raises(FileNotFoundError, match='log_map_archive') as i:
        read_vector_map(log)
    assert osp.join(log, 'map') in str(i.value)
