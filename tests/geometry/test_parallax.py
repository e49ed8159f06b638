import numpy as np

from projects.maprf.geometry import segment_plane_angles


def test_a_camera_driving_along_a_line_sees_one_plane():
    starts, ends = np.array([[0.0, 3.0, 0.0]]), np.array([[10.0, 3.0, 0.0]])
    along = segment_plane_angles(starts, ends, np.array([0.0, 0.0, 1.5]),
                                 np.array([20.0, 0.0, 1.5]))
    np.testing.assert_allclose(along, [0.0], atol=1e-6)
    # raised and moved sideways by 3 m: normals (0, -1, -2) and (0, 1, 0)
    aside = segment_plane_angles(starts, ends, np.array([0.0, 0.0, 1.5]),
                                 np.array([20.0, 3.0, 4.5]))
    np.testing.assert_allclose(aside, [np.degrees(np.arccos(1 / 5**0.5))])


def test_degenerate_segments_give_nan():
    starts = np.array([[0.0, 3.0, 0.0], [1.0, 0.0, 0.0]])
    ends = np.array([[0.0, 3.0, 0.0], [2.0, 0.0, 0.0]])
    out = segment_plane_angles(starts, ends, np.zeros(3), np.ones(3))
    assert np.isnan(out).all()
