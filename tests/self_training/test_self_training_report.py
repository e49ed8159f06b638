"""The self-training report: validation metrics in its shape and the
three files it writes."""
import json
import os.path as osp

from projects.maprf.self_training import (load_report, val_scores,
                                          write_report)

CLASSES = ('divider', 'ped_crossing', 'boundary')


def test_val_scores_from_the_metric_keys():
    metrics = {'chamfer/3d/mAP': 0.3, 'chamfer/3d/divider_AP': 0.6,
               'chamfer/3d/ped_crossing_AP': 0.2,
               'chamfer/3d/boundary_AP': 0.1, 'chamfer/bev/mAP': 0.4,
               'chamfer/bev/divider_AP': 0.7,
               'chamfer/bev/ped_crossing_AP': 0.3,
               'chamfer/bev/boundary_AP': 0.2, 'data_time': 1.0}
    scores = val_scores(metrics)
    assert scores['3d'] == dict(mAP=0.3, AP=dict(divider=0.6,
                                                 ped_crossing=0.2,
                                                 boundary=0.1))
    assert scores['bev']['AP']['divider'] == 0.7
    assert val_scores({'other/3d/mAP': 1.0}) == {}


def test_report_files(tmp_path):
    val = {s: dict(mAP=m, AP=dict(zip(CLASSES, (m, m, m))))
           for s, m in (('bev', 0.2), ('3d', 0.15))}
    rounds = [dict(round=0, label_set='ipm.json', checkpoint='r0.pth',
                   val=val, label_quality=None, seconds=dict(train=10.0)),
              dict(round=1, label_set='r1.json', checkpoint='r1.pth',
                   val=val, label_quality=val,
                   seconds=dict(predict=1.0, train=9.0))]
    folder = str(tmp_path / 'self_training')
    write_report(folder, rounds)
    with open(osp.join(folder, 'report.json')) as f:
        assert json.load(f) == dict(rounds=rounds)
    assert load_report(osp.join(folder, 'report.json')) == rounds
    assert load_report(osp.join(folder, 'missing.json')) == []
    with open(osp.join(folder, 'report.md')) as f:
        table = f.read().splitlines()
    assert table[-2].startswith('| 0 | 0.150 | 0.200 |')
    assert '| 0.150 | 0.200 | predict 1, train 9 |' in table[-1]
    with open(osp.join(folder, 'curves.png'), 'rb') as f:
        assert f.read(8) == b'\x89PNG\r\n\x1a\n'
