"""IPMLabeler on frames painted from known 3D lines: flat IPM on flat
ground, the elevation search on raised lines, errors; and the registry."""
import numpy as np
import pytest
import torch

from projects.maprf.geometry import project_points
from projects.maprf.label_generators import IPMLabeler
from projects.maprf.registry import LABEL_GENERATORS

W, H = 960, 540
K = np.array([[480.0, 0.0, W / 2], [0.0, 480.0, H / 2], [0.0, 0.0, 1.0]])
# a forward camera 1.5 m above the ego origin (x forward, y left, z up)
CAM2EGO = np.array([[0.0, 0.0, 1.0, 0.5], [-1.0, 0.0, 0.0, 0.0],
                    [0.0, -1.0, 0.0, 1.5], [0.0, 0.0, 0.0, 1.0]])


def _frame(token, x, lines):
    """A frame of one camera with the ego at (x, 0, 0) of the world;
    ``lines`` are (instance, class, (N, 3) world points) painted as 2D
    labels."""
    pose = np.eye(4)
    pose[0, 3] = x
    semantic = np.full((H, W), 255, np.uint8)
    instance = np.zeros((H, W), np.int32)
    for inst, cls, points in lines:
        ego = points - pose[:3, 3]
        uv, depth = project_points(torch.from_numpy(ego), torch.from_numpy(K),
                                   torch.from_numpy(CAM2EGO))
        uv = np.round(uv.numpy()).astype(int)
        ok = ((depth.numpy() > 0.5) & (uv[:, 0] >= 0) & (uv[:, 0] < W) &
              (uv[:, 1] >= 0) & (uv[:, 1] < H))
        semantic[uv[ok, 1], uv[ok, 0]] = cls
        instance[uv[ok, 1], uv[ok, 0]] = inst
    return dict(token=token, scene='s', ego2global=pose,
                cams=[dict(name='CAM_FRONT', K=K, cam2ego=CAM2EGO)],
                labels2d=[dict(semantic=semantic, instance=instance)])


def _line(start, end, step=0.01):
    t = np.linspace(0, 1, int(np.linalg.norm(np.subtract(end, start)) /
                              step) + 2)[:, None]
    return np.asarray(start) + t * (np.subtract(end, start))


def test_flat_ipm_on_flat_ground():
    divider = _line([4, 2, 0], [25, 2, 0])
    sample = _frame('s/0', 0.0, [(1, 0, divider)])
    elements = IPMLabeler(mode='flat').label_frame(sample, [])
    assert elements.labels.tolist() == [0]
    line = elements.points[0]
    np.testing.assert_allclose(line[:, 1], 2.0, atol=0.15)
    np.testing.assert_allclose(line[:, 2], 0.0, atol=1e-9)
    assert line[:, 0].min() < 5 and line[:, 0].max() > 22


@pytest.mark.parametrize('sides', [1, 2])
def test_elevation_finds_a_raised_crossing_line(sides):
    """A line across the road 0.4 m above the ground plane: flat IPM puts
    it too far; the consistency search over three frames finds its height
    and distance, with one cross slope or two (two slopes rising away from
    the ego on both sides would take its height: a trough is refused)."""
    across = _line([14, -4, 0.4], [14, 4, 0.4])
    frames = [_frame(f's/{i}', x, [(5, 0, across)])
              for i, x in enumerate((0.0, -5.0, 5.0))]
    flat = IPMLabeler(mode='flat').label_frame(frames[0], frames[1:])
    assert flat.points[0][:, 0].mean() > 16  # 14 * 1.5 / 1.1 = 19 m
    labeler = IPMLabeler(mode='elevation', surface='plane',
                         prior_weight=0.0, cross_slope_sides=sides)
    elements = labeler.label_frame(frames[0], frames[1:])
    line = elements.points[0]
    np.testing.assert_allclose(line[:, 0], 14.0, atol=0.5)
    np.testing.assert_allclose(line[:, 2], 0.4, atol=0.06)


def test_the_cross_slope_tilts_the_ground_under_lines_along_the_drive():
    """A road that rises 4 % to the left: a line along the drive at y = 5
    cannot show its height (any height gives it the same image in every
    frame), but a crossing line across the road does; the frame's cross
    slope from it puts the line along the drive where it is."""
    slope = 0.04

    def tilted(line):
        line[:, 2] = slope * line[:, 1]
        return line

    across = tilted(_line([14, -5, 0], [14, 5, 0]))
    along = tilted(_line([4, 5, 0], [25, 5, 0]))
    frames = [_frame(f's/{i}', x, [(5, 0, across), (6, 2, along)])
              for i, x in enumerate((0.0, -5.0, 5.0))]
    level = IPMLabeler(surface='plane', cross_slope_range=0.0)
    tilt = IPMLabeler(surface='plane', cross_slope_range=0.06,
                      cross_slope_prior=0.0)
    for labeler, error in ((level, 0.6), (tilt, 0.15)):
        elements = labeler.label_frame(frames[0], frames[1:])
        line = elements.points[elements.labels == 2][0]
        near = line[:, 0] < 15
        if labeler is level:  # the line pushed outwards: 5 * 1.5 / 1.3
            assert np.abs(line[near, 1] - 5).mean() > error
        else:
            np.testing.assert_allclose(line[near, 1], 5.0, atol=error)
            np.testing.assert_allclose(line[near, 2], 0.2, atol=0.05)


def test_two_cross_slopes_follow_a_crowned_road():
    """A road crowned at the ego's lane, falling 3 % to either side: one
    cross slope cannot lower both sides, so the lines along the drive at
    y = +-5 (4.5 m out of place: 5 * 1.35 / 1.5) stay where flat ground
    puts them; one slope per side, found from the crossing's two halves,
    puts both where they are."""
    fall = 0.03

    def crowned(line):
        line[:, 2] = -fall * np.abs(line[:, 1])
        return line

    across = crowned(_line([14, -5, 0], [14, 5, 0]))
    left = crowned(_line([4, 5, 0], [25, 5, 0]))
    right = crowned(_line([4, -5, 0], [25, -5, 0]))
    frames = [_frame(f's/{i}', x, [(5, 1, across), (6, 2, left),
                                   (7, 2, right)])
              for i, x in enumerate((0.0, -5.0, 5.0))]
    for sides in (1, 2):
        labeler = IPMLabeler(surface='plane', cross_slope_range=0.06,
                             cross_slope_prior=0.0, cross_slope_sides=sides)
        elements = labeler.label_frame(frames[0], frames[1:])
        lines = elements.points[elements.labels == 2]
        offsets = [np.abs(np.abs(line[line[:, 0] < 15, 1]) - 5).mean()
                   for line in lines]
        assert len(lines) == 2
        if sides == 1:
            assert max(offsets) > 0.3
        else:
            assert max(offsets) < 0.15
            for line in lines:
                near = line[:, 0] < 15
                np.testing.assert_allclose(line[near, 2], -0.15, atol=0.05)


def test_the_prior_keeps_the_ground_where_evidence_is_weak():
    """A line along the drive projects onto the same image line from every
    height; the prior keeps it on the ground."""
    along = _line([4, 3, 0], [40, 3, 0])
    frames = [_frame(f's/{i}', x, [(2, 2, along)])
              for i, x in enumerate((0.0, -3.0, 3.0))]
    labeler = IPMLabeler(mode='elevation', surface='plane')
    elements = labeler.label_frame(frames[0], frames[1:])
    np.testing.assert_allclose(elements.points[0][:, 2], 0.0, atol=1e-9)


def test_frames_without_labels_or_neighbours():
    empty = _frame('s/0', 0.0, [])
    elements = IPMLabeler(mode='flat').label_frame(empty, [])
    assert len(elements) == 0 and elements.points.shape[1:] == (20, 3)


def test_settings_are_checked_and_errors_name_the_frame():
    with pytest.raises(ValueError, match='mode'):
        IPMLabeler(mode='curved')
    with pytest.raises(ValueError, match='surface'):
        IPMLabeler(surface='mesh')
    with pytest.raises(ValueError, match='fine_step'):
        IPMLabeler(fine_step=0)
    with pytest.raises(ValueError, match='cross_slope_sides'):
        IPMLabeler(cross_slope_sides=3)
    sample = _frame('scene-x/007', 0.0, [(1, 0, _line([4, 2, 0],
                                                      [9, 2, 0]))])
    with pytest.raises(ValueError, match='scene-x/007'):
        IPMLabeler(surface='trajectory').label_frame(sample, [])


def test_registered_and_settings_round_trip():
    labeler = LABEL_GENERATORS.build(
        dict(type='IPMLabeler', mode='flat', ground_height=-0.33))
    settings = labeler.settings()
    assert settings['generator'] == 'IPMLabeler'
    rebuilt = IPMLabeler(**{k: v for k, v in settings.items()
                            if k != 'generator'})
    assert rebuilt.settings() == settings


def test_the_drive_surface_follows_a_ramp():
    """A road that starts to climb at 5 % where the ego stands: flat IPM
    pushes the line outwards and keeps it at z 0; the drive's ground from
    the poses (level, then pitched up the ramp) puts it on the road."""
    grade = 0.05
    road = _line([6, 2, 0], [40, 2, 0])
    road[:, 2] = grade * road[:, 0]
    sample = _frame('s/0', 0.0, [(1, 0, road)])
    up = np.array([-grade, 0.0, 1.0]) / np.hypot(grade, 1.0)
    ahead = np.array([1.0, 0.0, grade]) / np.hypot(grade, 1.0)
    poses = []
    for x in np.arange(-10.0, 50.0, 2.0):
        pose = np.eye(4)
        pose[0, 3] = x
        if x > 0:
            pose[:3, :3] = np.stack([ahead, np.cross(up, ahead), up], 1)
            pose[2, 3] = grade * x
        poses.append(pose)
    labeler = IPMLabeler(surface='trajectory', search_range=0.0)
    surface = labeler.scene_surface(np.array(poses))
    line = labeler.label_frame(sample, [], surface).points[0]
    np.testing.assert_allclose(line[:, 2], grade * line[:, 0], atol=0.1)
    np.testing.assert_allclose(line[:, 1], 2.0, atol=0.15)
    flat = IPMLabeler(mode='flat').label_frame(sample, []).points[0]
    assert flat[:, 1].max() > 2.5 and np.abs(flat[:, 2]).max() < 1e-9


def test_missing_neighbours_and_unlabelled_instances():
    """Instance id 0 is no label; a neighbour token that is not in the
    dataset is skipped."""
    divider = _line([4, 2, 0], [25, 2, 0])
    sample = _frame('s/0', 0.0, [(1, 0, divider),
                                 (0, 2, _line([4, -3, 0], [25, -3, 0]))])
    sample.update(frame_index=0, neighbours={'2.0': 's/9'})

    class Frames:
        data_list = [sample]

        def __len__(self):
            return 1

        def __getitem__(self, i):
            return sample

        def index_of(self, token):
            return {'s/0': 0}[token]

    labels = IPMLabeler(surface='plane').label_dataset(Frames(),
                                                       progress=False)
    assert labels['s/0'].labels.tolist() == [0]


class _Scene:
    """A dataset of frames (sample contract dicts with ``frame_index`` and
    ``neighbours``), one scene."""

    def __init__(self, frames):
        self.data_list = frames

    def __len__(self):
        return len(self.data_list)

    def __getitem__(self, i):
        return self.data_list[i]

    def index_of(self, token):
        return [f['token'] for f in self.data_list].index(token)


def test_a_standing_ego_takes_neighbours_far_enough_to_see_heights():
    """The ego drives, then stands still for four frames. Frame 5's
    neighbour (the frame before) sees the raised line from the same place,
    so no height is more consistent than another; with ``min_baseline``
    the last frame 4 m back scores it and finds its height and distance."""
    across = _line([14, -4, 0.4], [14, 4, 0.4])
    frames = [_frame(f's/{i}', x, [(5, 0, across)])
              for i, x in enumerate((-10.0, -5.0, 0.0, 0.0, 0.0, 0.0))]
    for i, frame in enumerate(frames):
        frame.update(frame_index=i,
                     neighbours={'-1.0': f's/{i - 1}' if i else None})
    lines = {}
    for baseline in (0.0, 4.0):
        labeler = IPMLabeler(surface='plane', prior_weight=0.0,
                             min_baseline=baseline)
        labels = labeler.label_dataset(_Scene(frames), progress=False)
        lines[baseline] = labels['s/5'].points[0]
    assert lines[0.0][:, 0].mean() > 16  # on the ground plane: 19 m
    np.testing.assert_allclose(lines[4.0][:, 0], 14.0, atol=0.5)
    np.testing.assert_allclose(lines[4.0][:, 2], 0.4, atol=0.06)
