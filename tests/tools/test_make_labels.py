"""tools/make_labels.py: label sets from 2D labels alone (the GT files are
deleted first: the weak-supervision firewall), provenance, errors, and
elevation labels nearer the GT than flat ones on hilly ground."""
import json
import os.path as osp
import shutil
import subprocess
import sys

import cv2
import numpy as np
import pytest

from projects.maprf.data_preparation import prepare_synthetic
from projects.maprf.datasets import SyntheticMapDataset
from projects.maprf.evaluation import chamfer_ap
from projects.maprf.label_generators import (IPMLabeler, LabelSetWriter,
                                             label_set_provenance)
from projects.maprf.structures import MapElements, load_map_json


# Scene 0 of world seed 10 (hilly): the GT's z spans 1.2 to 1.5 m in every
# frame within the perception range.
HILLY_SEED = 10


def tool(repo_root, name, *args):
    return subprocess.run([sys.executable, f'{repo_root}/tools/{name}', *args],
                          capture_output=True, text=True)


@pytest.fixture(scope='module')
def roots(tmp_path_factory):
    """A small hilly world, and a copy of it without its GT files."""
    base = tmp_path_factory.mktemp('labels')
    root = str(base / 'with_gt')
    prepare_synthetic(dict(data_root=root, world=dict(frames=20),
                           scenes=dict(train=1)))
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
    assert meta['source']['generator'] == 'maprf-synthetic-2'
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


def _refused_for_the_missing_gt(proc, root, split='train'):
    """An analysis tool run on a data root without its GT: a one-line
    error naming the missing file, no traceback, a failing exit status."""
    assert proc.returncode == 1, (proc.returncode, proc.stderr[-2000:])
    last = proc.stderr.strip().splitlines()[-1]
    missing = osp.join(root, 'gt', f'{split}.json')
    assert last.startswith('error: ') and 'not found' in last, last
    assert last.endswith(missing), last
    assert 'Traceback' not in proc.stderr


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
    _refused_for_the_missing_gt(proc, blind)
    assert proc.stdout == ''  # no figures


def test_an_interrupted_run_resumes(repo_root, roots, tmp_path):
    """Finished scenes in LABELS.json.partial/ are kept, not relabelled; a
    partial run with other settings is refused."""
    root, blind = roots
    out = str(tmp_path / 'labels.json')
    partial = out + '.partial'
    frames = SyntheticMapDataset(blind, 'train', dict(frames=20),
                                 dict(train=1), load_images=False)
    provenance = label_set_provenance(IPMLabeler(mode='flat'), frames,
                                      'train')
    tokens = [f'syn-train-0000/{i:03d}' for i in range(20)]
    LabelSetWriter(out, provenance).add(
        'syn-train-0000', {t: MapElements.empty(20) for t in tokens})
    proc = tool(repo_root, 'make_labels.py', 'ipm', '--data', blind,
                '--mode', 'flat', '--out', out)
    assert proc.returncode == 0, proc.stderr
    assert 'resuming: 1 scenes' in proc.stdout
    labels = load_map_json(out).samples
    assert list(labels) == tokens
    assert all(len(s.labels) == 0 for s in labels.values())  # not redone
    assert not osp.exists(partial)

    LabelSetWriter(out, dict(provenance, split='val'))
    proc = tool(repo_root, 'make_labels.py', 'ipm', '--data', blind,
                '--mode', 'flat', '--out', out)
    assert proc.returncode != 0 and 'delete it' in proc.stderr


def test_elevation_beats_flat_on_hilly_ground(repo_root, tmp_path):
    """On a scene whose ground really leaves the ego plane, the default
    elevation labels (the drive's ground from the poses, raised per
    instance) are nearer the GT in 3D than flat IPM. Measured (20 frames,
    112 x 63): 3D mAP 0.341 against 0.208, BEV 0.361 against 0.242; the
    labeller is deterministic, the margin asserted is 0.1."""
    root = str(tmp_path / 'hilly')
    prepare_synthetic(dict(data_root=root, world=dict(frames=20),
                           scenes=dict(train=1), seed=HILLY_SEED))
    gt_file = str(tmp_path / 'gt_train.json')
    shutil.move(osp.join(root, 'gt', 'train.json'), gt_file)
    shutil.rmtree(osp.join(root, 'gt'))  # labels from 2D labels alone
    gt = load_map_json(gt_file).samples
    spans = [np.ptp(np.concatenate(s.polylines)[:, 2]) for s in gt.values()]
    assert np.median(spans) > 1.0  # the premise: the ground is not a plane
    maps = {}
    for mode in ('flat', 'elevation'):
        out = str(tmp_path / f'{mode}.json')
        proc = tool(repo_root, 'make_labels.py', 'ipm', '--data', root,
                    '--mode', mode, '--out', out, '--quiet')
        assert proc.returncode == 0, proc.stderr
        maps[mode] = chamfer_ap(load_map_json(out).samples, gt, dims=3).mAP
    assert maps['elevation'] > maps['flat'] + 0.1, maps


def test_label_diagnosis(repo_root, roots, tmp_path):
    """The stages' figures for the labeler's points and the true surface's;
    the cache is reused, and bad options are named."""
    root, blind = roots
    cache, out = str(tmp_path / 'lifted.npz'), str(tmp_path / 'd.json')
    args = ['--data', root, '--mode', 'flat', '--cache', cache, '--quiet']
    proc = tool(repo_root, 'label_diagnosis.py', *args, '--out', out)
    assert proc.returncode == 0, proc.stderr
    assert '| true | mAP |' in proc.stdout
    with open(out) as f:
        figures = json.load(f)
    assert figures['frames'] == 20
    ipm, true = figures['ipm'], figures['true']
    # every pixel on the true surface lands on its GT line (label width and
    # pixel size only); flat IPM puts the boundaries, off the drive's
    # lane, well away from theirs
    assert true['lift']['3d']['divider']['median'] < 0.2
    assert (ipm['lift']['3d']['boundary']['median'] >
            2 * true['lift']['3d']['boundary']['median'])
    assert true['fit']['3d']['mAP'] > ipm['fit']['3d']['mAP']
    assert true['grouping']['divider']['gt'] > 0
    # flat IPM is off the true surface most where the ground is not flat
    rays = figures['rays']
    assert rays['divider']['rays'] > 0
    assert (rays['boundary']['height_median'] >
            rays['divider']['height_median'])
    assert 0 <= rays['boundary']['bev_over_1m'] <= 1
    bands = rays['boundary']['height_mean_by_band']
    assert len(bands) == 4 and any(v is not None for v in bands)
    assert 'mean height error' in proc.stdout
    proc = tool(repo_root, 'label_diagnosis.py', *args, '--fit-options',
                'max_gap=1.0', '--per-scene', '--out', out)
    assert proc.returncode == 0, proc.stderr
    assert f'lifted points from {cache}' in proc.stderr
    with open(out) as f:
        figures = json.load(f)
    (scene, alone), = figures['scenes'].items()  # one scene: its figures
    assert scene.startswith('syn-train-')  # are the pooled ones
    assert alone['ipm']['fit'] == figures['ipm']['fit']
    assert alone['true']['grouping'] == figures['true']['grouping']
    assert f'| {scene} | mAP |' in proc.stdout
    assert '| pooled | mAP |' in proc.stdout
    proc = tool(repo_root, 'label_diagnosis.py', *args, '--per-scene',
                '--held-out', scene, '--out', out)
    assert proc.returncode == 0, proc.stderr
    with open(out) as f:
        figures = json.load(f)
    assert (figures['held_out']['ipm']['fit'] ==
            figures['scenes'][scene]['ipm']['fit'] != {})
    assert '| pooled, held out | mAP |' in proc.stdout
    proc = tool(repo_root, 'label_diagnosis.py', *args, '--per-scene',
                '--held-out', 'no-such-scene')
    assert proc.returncode != 0 and 'no-such-scene' in proc.stderr
    proc = tool(repo_root, 'label_diagnosis.py', *args, '--fit-options',
                'no_such_option=1')
    assert proc.returncode != 0 and 'no_such_option' in proc.stderr
    # without the GT it stops before lifting anything: no cache, no figures
    cache, out = str(tmp_path / 'blind.npz'), str(tmp_path / 'blind.json')
    proc = tool(repo_root, 'label_diagnosis.py', '--data', blind, '--mode',
                'flat', '--cache', cache, '--out', out, '--quiet')
    _refused_for_the_missing_gt(proc, blind)
    assert proc.stdout == ''
    assert not osp.exists(cache) and not osp.exists(out)
