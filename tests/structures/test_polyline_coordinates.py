import numpy as np
import pytest

from projects.maprf.structures import polyline_coordinates


def test_station_and_offset_on_an_arc():
    # a counter-clockwise arc of radius 50 m, vertices every ~0.5 m
    radius = 50.0
    angle = np.linspace(0, np.pi / 2, 158)
    arc = radius * np.stack([np.sin(angle), 1 - np.cos(angle)], 1)
    rng = np.random.default_rng(0)
    true_angle = rng.uniform(0.05, np.pi / 2 - 0.05, 500)
    true_offset = rng.uniform(-12, 12, 500)  # left of the direction: inwards
    r = radius - true_offset
    points = np.stack([r * np.sin(true_angle),
                       radius - r * np.cos(true_angle)], 1)
    station, offset = polyline_coordinates(points, arc)
    # the chords run up to ~0.6 mm inside the circle
    np.testing.assert_allclose(offset, true_offset, atol=2e-3)
    # stations are the polyline's: across a chord the foot moves by up to
    # |offset| * (half the chord's turn) = 12 m * 0.005 from the arc's
    np.testing.assert_allclose(station, radius * true_angle, atol=0.065)


def test_the_ends_extend_the_line():
    line = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    station, offset = polyline_coordinates(
        np.array([[-3.0, 1.0], [5.0, -2.0], [1.5, 0.25]]), line)
    np.testing.assert_allclose(station, [-3.0, 5.0, 1.5])
    np.testing.assert_allclose(offset, [1.0, -2.0, 0.25])


def test_bad_polylines_are_refused():
    with pytest.raises(ValueError, match='2 vertices'):
        polyline_coordinates(np.zeros((1, 2)), np.zeros((1, 2)))
    with pytest.raises(ValueError, match='repeats a vertex'):
        polyline_coordinates(np.zeros((1, 2)),
                             np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]))
