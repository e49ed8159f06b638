import numpy as np
import shapely

from projects.maprf.datasets.synthetic.road_network import (EXTENT,
                                                            random_layout)


def test_layouts_have_every_class_and_sane_geometry():
    seen = set()
    junctions = 0
    for seed in range(12):
        layout = random_layout(np.random.default_rng(seed))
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
        # roads run out of the scene: boundaries end at its edge (1 m in),
        # never around an artificial road end
        edge = shapely.box(-EXTENT + 1, -EXTENT + 1, EXTENT - 1,
                           EXTENT - 1).boundary
        for label, points in layout.elements:
            if label == 2:
                for end in (points[0], points[-1]):
                    assert edge.distance(shapely.Point(end)) < 1e-6
        # boundaries are not cut in two at the outline's seam
        ends = np.array([p[[0, -1]] for label, p in layout.elements
                         if label == 2]).reshape(-1, 2)
        if len(ends) > 1:
            gaps = np.linalg.norm(ends[:, None] - ends[None], axis=-1)
            owner = np.arange(len(ends)) // 2
            gaps[owner[:, None] == owner[None]] = np.inf  # own two ends
            assert gaps.min() > 1e-6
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
