import numpy as np
import pytest
import shapely

from projects.maprf.data_preparation.synthetic.road_features import (
    RoadFeatures)
from projects.maprf.data_preparation.synthetic.road_network import (
    EXTENT, random_layout)
from projects.maprf.data_preparation.synthetic.scene import WorldSettings

LAYOUTS = [random_layout(np.random.default_rng(seed)) for seed in range(30)]


def test_layouts_have_every_class_and_sane_geometry():
    seen = set()
    junctions = 0
    for layout in LAYOUTS[:12]:
        junctions += layout.junction is not None
        outline = layout.description.road.boundary
        for label, points in layout.elements:
            seen.add(label)
            step = np.linalg.norm(np.diff(points, axis=0), axis=1)
            assert step.max() <= 1.0 + 1e-6  # ~1 m vertices
            if label == 1:  # crossings are closed rings
                np.testing.assert_allclose(points[0], points[-1])
            if label == 2:  # boundaries lie on the road's outline
                assert outline.distance(shapely.Point(points[len(points)
                                                            // 2])) < 0.03
        assert any(lane.forward for lane in layout.lanes)
        # the zebras' corners are vertices of their ring elements
        rings = [p for label, p in layout.elements if label == 1]
        for corners, _ in layout.description.crossings:
            assert any(
                all(np.min(np.linalg.norm(ring - c, axis=1)) < 1e-9
                    for c in corners) for ring in rings)
        # boundaries are the closed rings of the drivable area, every one
        # of its exterior and interior rings once (as in Argoverse 2); the
        # roads run out of the scene, so the exterior runs along its edge
        rings = [shapely.LinearRing(p) for label, p in layout.elements
                 if label == 2]
        road_rings = [ring for polygon in shapely.get_parts(
            layout.description.road)
            for ring in (polygon.exterior, *polygon.interiors)]
        assert len(rings) == len(road_rings)
        for ring in road_rings:
            assert sum(shapely.hausdorff_distance(ring, r) < 0.03
                       for r in rings) == 1
        edge = shapely.box(-EXTENT, -EXTENT, EXTENT, EXTENT).boundary
        assert any(edge.distance(shapely.Point(p)) < 1e-6
                   for ring in rings for p in ring.coords)
        if layout.side_lanes:  # the side road has dividers too
            side = shapely.MultiLineString(
                [lane.points for lane in layout.side_lanes])
            main = shapely.MultiLineString(
                [lane.points for lane in layout.lanes])
            assert any(
                side.distance(shapely.Point(p[len(p) // 2])) < 2.5
                and main.distance(shapely.Point(p[len(p) // 2])) > 5
                for label, p in layout.elements if label == 0)
    assert seen == {0, 1, 2}
    assert 0 < junctions < 12


def test_crossings_are_quadrilaterals_spanning_the_road():
    skews, depths = [], []
    for layout in LAYOUTS:
        road = layout.description.road
        for corners, along in layout.description.crossings:
            assert corners.shape == (4, 2)
            normal = np.array([-along[1], along[0]])
            for a, b in ((0, 3), (1, 2)):  # the edges across the road
                edge = corners[b] - corners[a]
                # from curb to curb (ends 0 to 0.4 m beyond, +-0.2 m jitter)
                assert road.contains(shapely.Point(corners[[a, b]].mean(0)))
                for end in corners[[a, b]]:
                    assert road.boundary.distance(shapely.Point(end)) < 0.5
                skews.append(np.degrees(np.arccos(
                    abs(edge @ normal) / np.linalg.norm(edge))))
            back, front = corners[[0, 3]].mean(0), corners[[1, 2]].mean(0)
            depths.append(abs((front - back) @ along) * np.cos(
                np.radians(skews[-1])))
    assert 2.8 < min(depths) and max(depths) < 6.5  # 3 to 6 m deep
    assert max(skews) > 15  # skewed where the arms meet at an angle
    assert np.median(skews) > 3  # and not rectangles (jittered corners)


def test_a_median_gives_two_dividers_and_a_boundary_within_a_metre():
    islands = 0
    for layout in LAYOUTS:
        dividers = [shapely.LineString(p) for label, p in layout.elements
                    if label == 0]
        for polygon in shapely.get_parts(layout.description.road):
            for ring in polygon.interiors:  # an island's boundary
                islands += 1
                near = [d for d in dividers if d.distance(ring) < 1.0]
                assert len(near) >= 2
                # one on each side: the island lies between them
                assert near[0].distance(near[1]) > ring.distance(near[0])
    assert islands >= 5


def _off(**off):
    return [random_layout(np.random.default_rng(seed), RoadFeatures(**off))
            for seed in range(30)]


def test_switched_off_features_leave_the_rest_of_the_layout():
    def islands(layout):
        return sum(len(p.interiors) for p in
                   shapely.get_parts(layout.description.road))

    def yellow(layout):
        return sum(m.colour == 'yellow' and m.pattern == 'solid'
                   for m in layout.description.markings)

    no_medians = _off(medians=False)
    assert sum(map(islands, LAYOUTS)) >= 5
    assert sum(map(islands, no_medians)) == 0
    # the same scenes: roads, junctions and crossings drawn alike
    for a, b in zip(LAYOUTS, no_medians):
        assert (a.junction is None) == (b.junction is None)
        assert len(a.description.crossings) == len(b.description.crossings)
    assert sum(map(yellow, no_medians)) < sum(map(yellow, LAYOUTS))

    square = _off(skewed_crossings=False)
    for layout in square:
        for corners, along in layout.description.crossings:
            across = corners[3] - corners[0]
            assert abs(across @ along) < 1e-6 * np.linalg.norm(across)
    # the same roads and lanes (driveways and islands keep off the
    # crossings, so they may differ)
    for a, b in zip(LAYOUTS, square):
        for p, q in zip(a.lanes + a.side_lanes, b.lanes + b.side_lanes):
            np.testing.assert_array_equal(p.points, q.points)

    flat = _off(cross_profiles=False)
    assert all(p.crown == 0 and p.cross_slope == 0
               for layout in flat for p in layout.profiles)
    assert any(p.crown > 0 for layout in LAYOUTS for p in layout.profiles)

    def area(layouts):
        return sum(layout.description.road.area for layout in layouts)

    assert area(_off(driveways=False)) < area(LAYOUTS)


def test_world_settings_name_an_unknown_feature():
    with pytest.raises(ValueError, match='kerbs'):
        WorldSettings(features=dict(kerbs=False))
    assert WorldSettings(features=dict(medians=True)).features == {}
