"""A label set's quality against a GT file (the self-training report's
label_quality), and that it reads the GT through the evaluators' reader."""
import numpy as np
import pytest

from projects.maprf.evaluation import label_quality
from projects.maprf.structures import (GTAccessError, MapJSONSample,
                                       dump_map_json)
from projects.maprf.utils import weak_supervision


def _frames(path, shift):
    line = np.stack([np.linspace(0, 20, 20), np.full(20, 2.0),
                     np.zeros(20)], 1)
    dump_map_json(path, [MapJSONSample(f's/{i:03d}', np.array([0, 2]),
                                       [line + shift, line - [0, 6, 0]
                                        + shift]) for i in range(3)],
                  with_scores=False)


@pytest.mark.parametrize('shift,expected', [(0.0, 1.0), (3.0, 0.0)])
def test_label_quality(tmp_path, shift, expected):
    gt, labels = str(tmp_path / 'gt.json'), str(tmp_path / 'labels.json')
    _frames(gt, 0.0)
    _frames(labels, np.array([0.0, shift, 0.0]))
    quality = label_quality(labels, gt)
    assert set(quality) == {'bev', '3d'}
    assert quality['3d']['AP']['divider'] == pytest.approx(expected)
    assert quality['3d']['AP']['ped_crossing'] == 0.0  # no crossing in GT


def test_label_quality_is_refused_inside_a_weak_stage(tmp_path):
    gt, labels = str(tmp_path / 'gt.json'), str(tmp_path / 'labels.json')
    _frames(gt, 0.0)
    _frames(labels, 0.0)
    with weak_supervision('a test round'):
        with pytest.raises(GTAccessError, match='a test round'):
            label_quality(labels, gt)
