import numpy as np
import shapely

from projects.maprf.datasets.synthetic.road_network import random_layout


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
                                                            // 2])) < 1e-6
        assert any(lane.forward for lane in layout.lanes)
    assert seen == {0, 1, 2}
    assert 0 < junctions < 12
