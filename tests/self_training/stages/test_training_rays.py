"""The MC-NeRF's training rays: auxiliary frames from timestamps,
background rays from unlabelled pixels, the pools file."""
import numpy as np
import pytest

from projects.maprf.datasets import frames_at_offsets
from projects.maprf.self_training.stages import (background_rays,
                                                 dump_ray_pools,
                                                 frame_training_rays,
                                                 load_ray_pools)
from projects.maprf.structures import NO_CLASS, NO_INSTANCE


def test_frames_at_offsets_from_timestamps():
    times = np.array([0.0, 0.5, 1.0, 1.5, 2.1, 3.0])
    found = frames_at_offsets(times, [-1.0, 1.0, 0.0], tolerance=0.15)
    assert found[:, 0].tolist() == [-1, -1, 0, 1, 2, 4]
    assert found[:, 1].tolist() == [2, 3, 4, -1, 5, -1]
    assert (found[:, 2] == -1).all()  # the frame itself is not auxiliary
    shuffled = frames_at_offsets(times[::-1], [1.0], tolerance=0.15)
    assert shuffled[:, 0].tolist() == [-1, 0, -1, 1, 2, 3]
    assert frames_at_offsets(times, []).shape == (6, 0)


def sample(token='s/000', x=0.0):
    semantic = np.full((10, 16), NO_CLASS, np.uint8)
    instance = np.zeros((10, 16), np.int32)
    semantic[6:8, 2:14], instance[6:8, 2:14] = 0, 4
    K = np.array([[10.0, 0, 8], [0, 10.0, 5], [0, 0, 1]])
    cam2ego = np.eye(4)
    cam2ego[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    pose = np.eye(4)
    pose[0, 3] = x
    return dict(token=token, ego2global=pose,
                cams=[dict(name='front', K=K, cam2ego=cam2ego)] * 2,
                labels2d=[dict(semantic=semantic, instance=instance)] * 2)


def test_background_rays_are_unlabelled_pixels():
    rng = np.random.default_rng(0)
    rays = background_rays(sample(), 50, rng)
    assert len(rays) == 50
    assert (rays.classes == NO_CLASS).all()
    assert (rays.instances == NO_INSTANCE).all()
    u, v = rays.pixels[:, 0], rays.pixels[:, 1]
    assert not ((v >= 6) & (v < 8) & (u >= 2) & (u < 14)).any()
    assert set(rays.cameras.tolist()) == {0, 1}
    assert len(background_rays(sample(), 10_000, rng)) == 2 * (160 - 24)


def test_frame_rays_move_into_the_frame_and_round_trip(tmp_path):
    rng = np.random.default_rng(0)
    rays = frame_training_rays([sample(), sample('s/020', x=10.0)], 30, 20,
                               rng)
    labelled = rays.classes != NO_CLASS
    assert labelled.sum() == 30 and (~labelled).sum() == 20
    assert set(rays.frames.tolist()) == {0, 1}
    # the second frame's cameras sit 10 m ahead in the first one's frame
    np.testing.assert_allclose(rays.origins[rays.frames == 1, 0], 10.0)
    path = str(tmp_path / 'rays.npz')
    dump_ray_pools(path, {'s/000': rays})
    back = load_ray_pools(path)['s/000']
    np.testing.assert_allclose(back.origins, rays.origins, atol=1e-6)
    for name in ('classes', 'instances', 'cameras', 'frames'):
        np.testing.assert_array_equal(getattr(back, name),
                                      getattr(rays, name))
    (tmp_path / 'bad.npz').write_bytes(b'not a zip')
    with pytest.raises(ValueError, match='bad.npz'):
        load_ray_pools(str(tmp_path / 'bad.npz'))
