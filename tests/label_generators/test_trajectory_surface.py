"""The drive's ground surface from poses."""
import numpy as np
import torch

from projects.maprf.label_generators.trajectory_surface import \
    trajectory_surface


def _poses_on_plane(a, b, c, xs, lift=0.0):
    """Ego poses driving along x on the plane z = a + b x + c y, their
    origins ``lift`` above it along its normal."""
    normal = np.array([-b, -c, 1.0]) / np.linalg.norm([-b, -c, 1.0])
    forward = np.array([1.0, 0.0, b]) / np.linalg.norm([1.0, 0.0, b])
    left = np.cross(normal, forward)
    poses = []
    for x in xs:
        pose = np.eye(4)
        pose[:3, :3] = np.stack([forward, left, normal], 1)
        pose[:3, 3] = [x, 0.0, a + b * x] + lift * normal
        poses.append(pose)
    return np.array(poses)


def test_a_graded_and_banked_road_is_recovered_beside_and_beyond():
    a, b, c = 1.0, 0.06, -0.03
    poses = _poses_on_plane(a, b, c, np.linspace(0, 40, 30))
    field = trajectory_surface(poses, margin=30.0, resolution=0.5)
    rng = np.random.default_rng(0)
    xy = rng.uniform([-20, -15], [60, 15], size=(500, 2))  # ahead, behind
    z = field.sample(torch.from_numpy(xy)).numpy()
    np.testing.assert_allclose(z, a + b * xy[:, 0] + c * xy[:, 1],
                               atol=1e-9)


def test_ground_height_moves_the_origin_to_the_ground():
    a, b, c = -2.0, 0.0, 0.05
    poses = _poses_on_plane(a, b, c, np.linspace(0, 20, 10), lift=0.33)
    field = trajectory_surface(poses, ground_height=-0.33, margin=10.0)
    xy = np.array([[5.0, 3.0], [12.0, -4.0]])
    z = field.sample(torch.from_numpy(xy)).numpy()
    np.testing.assert_allclose(z, a + c * xy[:, 1], atol=1e-9)


def test_each_place_follows_the_nearest_pose():
    """A crest: the ground rises, then falls; the surface follows it."""
    xs = np.linspace(0, 60, 61)
    poses = []
    for x in xs:
        slope = 0.1 if x < 30 else -0.1
        z = 0.1 * x if x < 30 else 6.0 - 0.1 * (x - 30)
        poses.append(_poses_on_plane(z - slope * x, slope, 0.0, [x])[0])
    field = trajectory_surface(np.array(poses), margin=5.0)
    z = field.sample(torch.tensor([[10.0, 2.0], [50.0, -2.0]],
                                  dtype=torch.float64)).numpy()
    np.testing.assert_allclose(z, [1.0, 4.0], atol=0.06)
