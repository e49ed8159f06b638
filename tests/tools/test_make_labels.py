"""tools/make_labels.py: label sets from 2D labels alone (the GT files are
deleted first: the weak-supervision firewall), provenance, errors."""
import json
import os
import os.path as osp
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest

from projects.maprf.datasets import SyntheticMapDataset
from projects.maprf.evaluation import chamfer_ap
from projects.maprf.label_generators import IPMLabeler
from projects.maprf.structures import (MapJSONSample, dump_map_json,
                                       load_map_json)


def tool(repo_root, name, *args):
    return subprocess.run([sys.executable, f'{repo_root}/tools/{name}', *args],
                          capture_output=True, text=True)


@pytest.fixture(scope='module')
def roots(tmp_path_factory):
    """A small hilly world, and a copy of it without its GT files."""
    base = tmp_path_factory.mktemp('labels')
    root = str(base / 'with_gt')
    SyntheticMapDataset(root, 'train', dict(frames=20), dict(train=1))
    blind = str(base / 'without_gt')
    shutil.copytree(root, blind)
    shutil.rmtree(osp.join(blind, 'gt'))
    return root, blind


@pytest.mark.parametrize('args', [
    ['--mode', 'flat'],
    ['--mode', 'elevation', '--surface', 'plane'],
    ['--mode', 'elevation', '--options', 'accumulate=True'],
])
def test_label_sets_without_gt(repo_root, roots, tmp_path, args):
    root, blind = roots
    out = str(tmp_path / 'labels.json')
    proc = tool(repo_root, 'make_labels.py', 'ipm', '--data', blind,
                '--split', 'train', '--out', out, *args)
    assert proc.returncode == 0, proc.stderr
    assert 'IPM' in proc.stderr  # the progress bar
    with open(out) as f:
        raw = json.load(f)
    assert all('score' not in e for s in raw['samples']
               for e in s['elements'])
    meta = raw['meta']
    assert meta['label_set'] == 'ipm' and meta['split'] == 'train'
    assert meta['generator']['generator'] == 'IPMLabeler'
    assert meta['generator']['mode'] == args[1]
    assert meta['source']['generator'] == 'maprf-synthetic-1'
    assert meta['dims'] == 3 and meta['frames'] == 20
    labels = load_map_json(out).samples
    gt = load_map_json(osp.join(root, 'gt', 'train.json')).samples
    assert list(labels) == list(gt)
    result = chamfer_ap(labels, gt, dims=3)
    assert result.mAP > 0.1  # the labels are the frames' own geometry
    png = str(tmp_path / 'cmp.png')
    proc = tool(repo_root, 'visualize.py', root, '--token',
                'syn-train-0000/005', '--labels', f'a={out}', f'b={out}',
                '--out', png)
    assert proc.returncode == 0, proc.stderr
    image = cv2.imread(png)
    assert image is not None and image.shape[1] > 600


def test_errors(repo_root, roots, tmp_path):
    root, _ = roots
    proc = tool(repo_root, 'make_labels.py', 'ipm', '--data',
                str(tmp_path / 'nothing'), '--out', str(tmp_path / 'x.json'))
    assert proc.returncode != 0 and 'info file not found' in proc.stderr
    proc = tool(repo_root, 'make_labels.py', 'ipm', '--data', root,
                '--options', 'no_such_option=1', '--out',
                str(tmp_path / 'x.json'))
    assert proc.returncode != 0 and 'no_such_option' in proc.stderr
    assert not osp.exists(tmp_path / 'x.json')
    proc = tool(repo_root, 'visualize.py', root, '--labels', 'nofile',
                '--out', str(tmp_path / 'x.png'))
    assert proc.returncode != 0 and 'NAME=FILE' in proc.stderr


def test_ipm_bounds(repo_root, roots):
    root, blind = roots
    proc = tool(repo_root, 'ipm_bounds.py', '--data', root)
    assert proc.returncode == 0, proc.stderr
    figures = json.loads(proc.stdout)
    assert figures['frames'] == 20
    for name in ('true_surface', 'ideal_planes', 'ideal_drive_ground',
                 'ideal_tilted_planes'):
        assert 0 < figures[f'{name}_3d_mAP'] <= 1
    proc = tool(repo_root, 'ipm_bounds.py', '--data', blind)
    assert proc.returncode != 0 and 'gt' in proc.stderr


def test_an_interrupted_run_resumes(repo_root, roots, tmp_path):
    """Finished scenes in LABELS.json.partial/ are kept, not relabelled; a
    partial run with other settings is refused."""
    root, blind = roots
    out = str(tmp_path / 'labels.json')
    partial = out + '.partial'
    os.makedirs(partial)
    run = dict(generator=IPMLabeler(mode='flat').settings(),
               data_root=osp.abspath(blind), split='train')
    with open(osp.join(partial, 'run.json'), 'w') as f:
        json.dump(run, f)
    tokens = [f'syn-train-0000/{i:03d}' for i in range(20)]
    dump_map_json(osp.join(partial, 'syn-train-0000.scene.json'),
                  [MapJSONSample(t, np.zeros(0, np.int64), [], np.zeros(0))
                   for t in tokens], meta=dict(scene='syn-train-0000'),
                  with_scores=False)
    proc = tool(repo_root, 'make_labels.py', 'ipm', '--data', blind,
                '--mode', 'flat', '--out', out)
    assert proc.returncode == 0, proc.stderr
    assert 'resuming: 1 scenes' in proc.stdout
    labels = load_map_json(out).samples
    assert list(labels) == tokens
    assert all(len(s.labels) == 0 for s in labels.values())  # not redone
    assert not osp.exists(partial)

    os.makedirs(partial)
    with open(osp.join(partial, 'run.json'), 'w') as f:
        json.dump(dict(run, split='val'), f)
    proc = tool(repo_root, 'make_labels.py', 'ipm', '--data', blind,
                '--mode', 'flat', '--out', out)
    assert proc.returncode != 0 and 'delete it' in proc.stderr
