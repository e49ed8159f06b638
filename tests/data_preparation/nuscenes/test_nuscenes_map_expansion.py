"""GT map elements of a small synthetic map expansion: dividers one per
line, overlapping crossings merged, boundaries outlining the union of the
road_segment and lane polygons, records outside the scene's region left
out; the region; malformed records."""
import json
import os

import numpy as np
import pytest
import shapely

from projects.maprf.data_preparation.nuscenes import (load_map_expansion,
                                                      scene_map_elements,
                                                      scene_region)

PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def _expansion(tmp_path, far=500.0):
    """Two adjacent 40 x 10 m squares (a road segment and a lane), two
    overlapping crossings and one apart, two dividers; and a copy of the
    road segment, a crossing and a divider ``far`` metres east."""
    spec = {k: [] for k in ('node', 'line', 'polygon', 'road_divider',
                            'lane_divider', 'ped_crossing', 'road_segment',
                            'lane')}

    def nodes(xy):
        out = []
        for x, y in xy:
            out.append(f'n{len(spec["node"])}')
            spec['node'].append(dict(token=out[-1], x=x, y=y))
        return out

    def polygon(layer, xy):
        token = f'p{len(spec["polygon"])}'
        spec['polygon'].append(dict(token=token, holes=[],
                                    exterior_node_tokens=nodes(xy)))
        spec[layer].append(dict(token=layer + token, polygon_token=token))

    def line(layer, xy):
        token = f'l{len(spec["line"])}'
        spec['line'].append(dict(token=token, node_tokens=nodes(xy)))
        spec[layer].append(dict(token=layer + token, line_token=token))

    for dx in (0.0, far):
        polygon('road_segment', [(dx - 20, -10), (dx, -10), (dx, 0),
                                 (dx - 20, 0)])
        polygon('ped_crossing', [(dx + 2, -9), (dx + 5, -9), (dx + 5, -4),
                                 (dx + 2, -4)])
        line('road_divider', [(dx - 20, -5), (dx + 20, -5)])
    polygon('lane', [(0, -10), (20, -10), (20, 0), (0, 0)])
    polygon('ped_crossing', [(3, -5), (6, -5), (6, -1), (3, -1)])
    polygon('ped_crossing', [(-15, -9), (-12, -9), (-12, -1), (-15, -1)])
    line('lane_divider', [(-20, -2), (20, -2)])
    os.makedirs(tmp_path / 'maps' / 'expansion')
    with open(tmp_path / 'maps' / 'expansion' / 'test-town.json', 'w') as f:
        json.dump(spec, f)
    return load_map_expansion(str(tmp_path), 'test-town')


def test_scene_elements(tmp_path):
    pose = np.eye(4)
    region = scene_region(pose[None], PC_RANGE)
    reach = np.hypot(30, 15) + 1
    assert np.allclose(region.bounds, (-reach, -reach, reach, reach))
    elements = scene_map_elements(_expansion(tmp_path), region)
    labels = [e.label for e in elements]
    assert labels == [0, 0, 1, 1, 2]
    assert [e.instance_id for e in elements] == [1, 2, 3, 4, 5]
    crossings = [shapely.Polygon(e.points[:, :2]) for e in elements
                 if e.label == 1]
    assert sorted(round(c.area, 6) for c in crossings) == [24.0, 25.0]
    assert all(shapely.LinearRing(e.points[:, :2]).is_ccw
               for e in elements if e.label == 1)
    ring = elements[-1].points
    assert np.allclose(ring[0], ring[-1]) and (ring[:, 2] == 0).all()
    # one outline around both squares: nothing along their shared edge
    assert shapely.Polygon(ring[:, :2]).equals(shapely.box(-20, -10, 20, 0))
    assert not shapely.LinearRing(ring[:, :2]).is_ccw


def test_malformed_records(tmp_path):
    _expansion(tmp_path)
    path = tmp_path / 'maps' / 'expansion' / 'test-town.json'
    spec = json.loads(path.read_text())
    spec['line'][0]['node_tokens'].append('no-such-node')
    path.write_text(json.dumps(spec))
    with pytest.raises(ValueError, match='missing node') as info:
        load_map_expansion(str(tmp_path), 'test-town')
    assert str(path) in str(info.value)
