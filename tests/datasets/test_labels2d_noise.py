"""2D-label noise: off by default, deterministic for a seed, frame and
camera, each kind doing what it says, applied by the datasets on load."""
import numpy as np
import pytest

from projects.maprf.datasets import Labels2DNoise
from projects.maprf.structures import MAX_INSTANCE, NO_CLASS


def _labels():
    """Three horizontal lines of 2 pixels (ids 1, 2, 3; classes 0, 1, 2)
    in a 60 x 90 camera."""
    semantic = np.full((60, 90), NO_CLASS, np.uint8)
    instance = np.zeros((60, 90), np.int32)
    for i, row in enumerate((10, 30, 50)):
        semantic[row:row + 2, 5:85] = i
        instance[row:row + 2, 5:85] = i + 1
    return semantic, instance


def _apply(noise, token='scene/000', camera=0, slot=0):
    return noise.apply(*_labels(), 3, token, camera, slot)


def test_off_by_default_and_checked():
    assert not Labels2DNoise()
    semantic, instance = _apply(Labels2DNoise())
    np.testing.assert_array_equal(semantic, _labels()[0])
    np.testing.assert_array_equal(instance, _labels()[1])
    with pytest.raises(ValueError, match='drop is a probability'):
        Labels2DNoise(drop=1.5)
    with pytest.raises(ValueError, match=r"unknown settings \['shift'\]"):
        Labels2DNoise.from_dict(dict(shift=2))


def test_deterministic_for_a_seed_frame_and_camera():
    noise = Labels2DNoise(jitter=2.0, drop=0.3, flip=0.3, split=0.3, seed=4)
    first = _apply(noise)
    again = _apply(Labels2DNoise(jitter=2.0, drop=0.3, flip=0.3, split=0.3,
                                 seed=4))
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    others = [_apply(noise, camera=1), _apply(noise, token='scene/001'),
              _apply(Labels2DNoise(jitter=2.0, drop=0.3, flip=0.3,
                                   split=0.3, seed=5))]
    for other in others:
        assert any((a != b).any() for a, b in zip(first, other))


def test_each_kind():
    semantic, instance = _apply(Labels2DNoise(drop=1.0))
    assert (semantic == NO_CLASS).all() and (instance == 0).all()
    clean_semantic, clean_instance = _labels()
    semantic, instance = _apply(Labels2DNoise(flip=1.0))
    np.testing.assert_array_equal(instance, clean_instance)
    labelled = clean_semantic != NO_CLASS
    assert (semantic[labelled] != clean_semantic[labelled]).all()
    for i in (1, 2, 3):  # one class per instance still
        assert len(np.unique(semantic[instance == i])) == 1
    semantic, instance = _apply(Labels2DNoise(split=1.0), slot=7)
    np.testing.assert_array_equal(semantic, clean_semantic)
    for i in (1, 2, 3):
        new = i + (MAX_INSTANCE + 1) * 8
        cols = np.nonzero(instance == new)[1]
        kept = np.nonzero(instance == i)[1]
        # cut across the line's axis at 30 to 70 % of its length
        assert 0.3 * 80 - 1 <= len(kept) / 2 <= 0.7 * 80 + 1
        assert cols.min() > kept.max() or cols.max() < kept.min()
    semantic, instance = _apply(Labels2DNoise(jitter=3.0))
    assert (semantic != clean_semantic).any()
    rows = [np.nonzero(instance == i)[0] for i in (1, 2, 3)]
    # displaced by a few pixels, not scattered
    assert all(abs(r.mean() - c - 0.5) < 10 for r, c in zip(rows,
                                                           (10, 30, 50)))
    assert abs(len(np.concatenate(rows)) - 3 * 160) < 0.5 * 3 * 160


def test_datasets_apply_it_on_load(tmp_path):
    from projects.maprf.data_preparation import prepare_synthetic
    from projects.maprf.datasets import SyntheticMapDataset
    world, scenes = dict(image_scale=0.03, frames=20), dict(train=1)
    root = str(tmp_path / 'syn')
    prepare_synthetic(dict(data_root=root, world=world, scenes=scenes))
    clean = SyntheticMapDataset(root, 'train', world, scenes,
                                load_images=False)
    noise = dict(drop=0.5, seed=1)
    noisy = SyntheticMapDataset(root, 'train', world, scenes,
                                load_images=False, labels2d_noise=noise)
    again = SyntheticMapDataset(root, 'train', world, scenes,
                                load_images=False, labels2d_noise=noise)
    kept = []
    for i in (0, 7):
        for a, b, c in zip(clean[i]['labels2d'], noisy[i]['labels2d'],
                           again[i]['labels2d']):
            np.testing.assert_array_equal(b['instance'], c['instance'])
            ids = set(np.unique(a['instance'])) - {0}
            left = set(np.unique(b['instance'])) - {0}
            assert left <= ids
            kept.append((len(left), len(ids)))
    left, total = np.sum(kept, axis=0)
    assert 0.2 * total < left < 0.8 * total
