"""Parts of shapely geometries: lines, valid polygons, rings of a union."""
import numpy as np
import shapely

from projects.maprf.structures import line_parts, polygon_parts, union_rings


def test_line_parts_of_nested_geometries():
    a = shapely.LineString([(0, 0), (1, 0)])
    b = shapely.LineString([(2, 0), (2, 3)])
    nested = shapely.GeometryCollection([
        shapely.MultiLineString([a, b]), shapely.Point(5, 5),
        shapely.LineString([(1, 1), (1, 1)]),  # zero length: dropped
        shapely.box(0, 0, 1, 1)])
    parts = line_parts(nested)
    assert [p.length for p in parts] == [1.0, 3.0]
    assert line_parts(shapely.LineString()) == []


def test_polygon_parts_are_valid_and_flat():
    bowtie = shapely.Polygon([(0, 0), (2, 2), (2, 0), (0, 2)])  # invalid
    parts = polygon_parts(shapely.GeometryCollection(
        [bowtie, shapely.LineString([(0, 0), (1, 1)]), shapely.box(5, 5, 6,
                                                                  6)]))
    assert all(p.geom_type == 'Polygon' and p.is_valid for p in parts)
    assert np.isclose(sum(p.area for p in parts), 2.0 + 1.0)
    assert polygon_parts(shapely.Polygon()) == []


def test_union_rings_orientation_and_holes():
    outer = shapely.box(0, 0, 10, 10).difference(shapely.box(4, 4, 6, 6))
    rings = union_rings([outer, shapely.box(9, 0, 12, 2),
                         shapely.box(20, 0, 21, 1)])
    assert len(rings) == 3  # the merged exterior, its hole, the far box
    for ring in rings:
        np.testing.assert_array_equal(ring[0], ring[-1])  # closed
    orientation = {round(shapely.Polygon(r).area, 6):
                   shapely.LinearRing(r).is_ccw for r in rings}
    # exteriors (the merged one, the far box) clockwise, the hole not
    assert orientation == {104.0: False, 4.0: True, 1.0: False}
