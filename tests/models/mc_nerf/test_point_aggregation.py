"""A sample's distance to the neural polylines (the density prior): the
segments of its neighbours' elements, never another element's."""
import torch

from projects.maprf.models.mc_nerf import (NeuralPoints,
                                           polyline_square_distances)
from projects.maprf.models.mc_nerf.ray_sampler import RaySamples


def points_of(polylines):
    positions = torch.cat(polylines)
    elements = torch.cat([torch.full((len(p), ), i)
                          for i, p in enumerate(polylines)])
    return NeuralPoints(positions, torch.zeros(len(positions), 4),
                        torch.zeros(len(positions), dtype=torch.long),
                        elements, 1)


def test_distance_to_the_segments_of_the_neighbours_elements():
    # element 0 runs along x at y = 0 with a 4 m gap between its points;
    # element 1 is a single point far off, listed right after it
    line = torch.tensor([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [8.0, 0.0, 0.0]])
    lone = torch.tensor([[2.0, 5.0, 0.0]])
    points = points_of([line, lone])
    positions = torch.tensor([[2.0, 1.0, 0.0],    # above the first segment
                              [6.0, 0.0, 2.0],    # above the second
                              [9.0, 0.0, 0.0],    # past the end: its point
                              [2.0, 4.0, 0.0]])   # the lone point
    neighbours = torch.tensor([[1, -1], [1, 2], [2, -1], [3, 1]])
    samples = RaySamples(positions, torch.zeros(4), torch.arange(4),
                         neighbours, 4)
    got = polyline_square_distances(samples, points)
    # the lone point (index 3) follows element 0's last point (index 2)
    # but is no segment of it: the last sample is 1 m from it, not on a
    # segment between them
    torch.testing.assert_close(got, torch.tensor([1.0, 4.0, 1.0, 1.0]))


def test_gradients_reach_the_positions():
    line = torch.tensor([[0.0, 0.0, 0.0], [4.0, 0.0, 0.0]],
                        requires_grad=True)
    points = points_of([line])
    samples = RaySamples(torch.tensor([[2.0, 0.0, 1.0]]), torch.zeros(1),
                         torch.zeros(1, dtype=torch.long),
                         torch.tensor([[0, 1]]), 1)
    polyline_square_distances(samples, points).sum().backward()
    # moving the segment up (towards the sample) shortens the distance
    assert (line.grad[:, 2] < 0).all()
