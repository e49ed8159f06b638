"""SceneFrames: frame order, auxiliary frames at the info's neighbours or
at time offsets, replaced where the ego stood still; the round's training
rays take theirs from the same lookup."""
import numpy as np

from projects.maprf.datasets import SceneFrames


class _Infos:
    def __init__(self, xs, neighbours):
        self.data_list = []
        for i, x in enumerate(xs):
            pose = np.eye(4)
            pose[0, 3] = x
            self.data_list.append(dict(
                token=f's/{i}', scene='s', frame_index=i,
                timestamp=0.5 * i, ego2global=pose.tolist(),
                neighbours={k: None if v is None else f's/{v}'
                            for k, v in neighbours(i).items()}))


def _scene(xs, neighbours):
    infos = _Infos(xs, neighbours)
    order = list(range(len(xs)))[::-1]  # given out of order
    return SceneFrames(infos, 's', order), infos.data_list


def test_neighbours_as_given_without_a_baseline():
    scene, infos = _scene([0, 1, 2, 3], lambda i: {'-1.0': i - 1 if i else
                                                   None, '1.0': 9})
    assert scene.tokens == ['s/0', 's/1', 's/2', 's/3']
    assert scene.neighbours(infos[2]) == ['s/1']  # s/9 is not in it


def test_a_neighbour_too_close_is_replaced_in_its_direction_of_time():
    xs = [-8, -2, 0, 0, 0, 1, 3, 6]
    scene, infos = _scene(xs, lambda i: {'-1.0': i - 1 if i else None,
                                         '1.0': i + 1 if i < 7 else None})
    # frame 3 stands: its neighbours 2 and 4 are where it is
    assert scene.neighbours(infos[3], 4.0) == ['s/0', 's/7']
    assert scene.neighbours(infos[3], 2.0) == ['s/1', 's/6']
    # far enough already: kept
    assert scene.neighbours(infos[7], 2.0) == ['s/6']
    # nothing far enough that way: the neighbour stays
    assert scene.neighbours(infos[3], 20.0) == ['s/2', 's/4']


def test_a_replaced_neighbour_that_duplicates_another_is_dropped():
    xs = [0, 0, 5]
    scene, infos = _scene(xs, lambda i: {'1.0': i + 1, '2.0': i + 2})
    assert scene.neighbours(infos[0], 4.0) == ['s/2']


def test_auxiliary_frames_at_time_offsets_are_replaced_alike():
    """Offsets from the timestamps (0.5 s apart) instead of the info's
    neighbours: the same frames, the same standing-ego replacement."""
    xs = [-8, -2, 0, 0, 0, 1, 3, 6]
    scene, infos = _scene(xs, lambda i: {})
    assert scene.neighbours(infos[3], 0.0, [-0.5, 0.5]) == ['s/2', 's/4']
    assert scene.neighbours(infos[3], 4.0, [-0.5, 0.5]) == ['s/0', 's/7']
    assert scene.neighbours(infos[3], 0.0, [-1.0, 10.0]) == ['s/1']
    assert scene.neighbours(infos[3], 0.0, [-0.7], tolerance=0.1) == []


def test_the_rounds_rays_of_a_standing_ego_come_from_frames_it_drove_to(
        monkeypatch):
    """make_ray_pools asks the scene's one lookup: with ``min_baseline``
    a standing frame's auxiliary rays come from frames metres away."""
    from projects.maprf.self_training import RaySettings
    from projects.maprf.self_training.stages import training_rays
    xs = [-8, -2, 0, 0, 0, 1, 3, 6]
    infos = _Infos(xs, lambda i: {})
    picked = {}

    def frame_rays(samples, labelled, background, rng):
        picked[samples[0]['token']] = [s['token'] for s in samples[1:]]
        return None

    infos.index_of = lambda token: int(token.split('/')[1])
    monkeypatch.setattr(training_rays, 'frame_training_rays', frame_rays)
    monkeypatch.setattr(SceneFrames, 'sample',
                        lambda self, token: dict(token=token))
    dict(training_rays.make_ray_pools(
        infos, RaySettings(aux_offsets=(-0.5, 0.5)), progress=False))
    assert picked['s/3'] == ['s/0', 's/7']
    dict(training_rays.make_ray_pools(
        infos, RaySettings(aux_offsets=(-0.5, 0.5), min_baseline=0.0),
        progress=False))
    assert picked['s/3'] == ['s/2', 's/4']
