"""Scenes as the GT sees them: frames of built scenes clipped to the
perception range."""
from collections import Counter

import numpy as np
import pytest

from projects.maprf.data_preparation.converters import frame_elements
from projects.maprf.data_preparation.synthetic import (WorldSettings,
                                                       build_scene)

SETTINGS = WorldSettings(terrain='flat', frames=20)


@pytest.fixture(scope='module')
def frames():
    """(world, pose) of every 4th frame of 6 flat-terrain scenes."""
    out = []
    for i in range(6):
        world, poses, _ = build_scene(np.random.default_rng([0, 0, i]),
                                      SETTINGS)
        out += [(world, pose) for pose in poses[::4]]
    return out


def test_boundary_rings_are_clipped_into_several_pieces(frames):
    split = 0
    for world, pose in frames:
        pieces = frame_elements(world.elements, pose, SETTINGS.pc_range)
        count = Counter(i for i, label, _ in pieces if label == 2)
        split += max(count.values(), default=0) >= 2
    assert split > len(frames) / 2  # e.g. a road's two edges: one ring


def test_crowned_roads_lift_the_boundaries_off_the_ego_ground(frames):
    # flat terrain: only the roads' crowns and cross slopes lift the
    # boundaries beside the ego off its ground plane (z = 0, ego frame)
    lift = []
    for world, pose in frames:
        pieces = frame_elements(world.elements, pose, SETTINGS.pc_range)
        points = np.concatenate([p for _, label, p in pieces if label == 2])
        lift.append(np.abs(points[np.abs(points[:, 0]) < 5, 2]).max())
    assert np.median(lift) > 0.05
    assert max(lift) > 0.2
