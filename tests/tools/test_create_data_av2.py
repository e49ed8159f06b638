"""tools/create_data.py av2 on the real AV2 fixture log (no images), and
on the fixture's replay written as a sensor log (with its images), through
IPM labels and training."""
import json
import os
import os.path as osp
import shutil
import subprocess
import sys

import numpy as np
import pytest

from projects.maprf.structures import load_map_json

LOG_ID = '7fab2350-7eaf-3b7e-a39d-6937a4c1bede'
FIREWALL = osp.join(osp.dirname(osp.abspath(__file__)), 'firewall')


def _fixture_log(repo_root):
    return osp.join(repo_root, 'tests', 'data', 'av2', LOG_ID)


def tool(repo_root, *args):
    return subprocess.run(
        [sys.executable, f'{repo_root}/tools/create_data.py', 'av2', *args],
        capture_output=True, text=True)


def test_convert_without_images(repo_root, tmp_path):
    pytest.importorskip('av2')
    root = tmp_path / 'root'
    os.makedirs(root / 'val')
    os.symlink(_fixture_log(repo_root), root / 'val' / LOG_ID)
    out = str(tmp_path / 'out')
    args = ['--root', str(root), '--out', out, '--no-images',
            '--image-scale', '0.05', '--frames-from', 'poses',
            '--frame-stride', '20', '--max-frames', '4', '--split', 'val',
            '--pc-range', '-20', '-10', '-5', '20', '10', '3']
    proc = tool(repo_root, *args)
    assert proc.returncode == 0, proc.stderr
    assert 'val logs' in proc.stderr  # the progress bar
    assert 'val: 1 logs, 4 frames' in proc.stdout
    with open(osp.join(out, 'gt', 'val.json')) as f:
        samples = json.load(f)['samples']
    assert len(samples) == 4
    for sample in samples:
        for element in sample['elements']:
            for x, y, _ in element['points']:
                assert abs(x) <= 20 + 1e-6 and abs(y) <= 10 + 1e-6
    with open(osp.join(out, 'meta.json')) as f:
        assert json.load(f)['settings']['pc_range'] == [-20, -10, -5, 20,
                                                        10, 3]
    proc = tool(repo_root, *args)  # finished: nothing to redo
    assert proc.returncode == 0 and 'val logs: 0log' in proc.stderr
    assert 'val: 1 logs, 4 frames' in proc.stdout


def test_errors_are_reported(repo_root, tmp_path):
    proc = tool(repo_root, '--root', str(tmp_path / 'none'), '--out',
                str(tmp_path / 'out'), '--no-images')
    assert proc.returncode != 0 and 'root not found' in proc.stderr
    split_file = tmp_path / 'split.json'
    split_file.write_text('[1, 2]')
    os.makedirs(tmp_path / 'root' / 'val')
    proc = tool(repo_root, '--root', str(tmp_path / 'root'), '--out',
                str(tmp_path / 'out'), '--split-file', str(split_file))
    assert proc.returncode != 0 and str(split_file) in proc.stderr
    assert not osp.exists(tmp_path / 'out')
    split_file.write_text(json.dumps({'../../etc': [LOG_ID]}))
    proc = tool(repo_root, '--root', str(tmp_path / 'root'), '--out',
                str(tmp_path / 'out'), '--split-file', str(split_file))
    assert proc.returncode != 0 and 'Traceback' not in proc.stderr
    assert f"{split_file}: split name '../../etc' cannot be" in proc.stderr
    assert not osp.exists(tmp_path / 'out')


def _run(repo_root, *args, env=None):
    proc = subprocess.run([sys.executable, *args], capture_output=True,
                          text=True, cwd=repo_root,
                          env=dict(os.environ, OMP_NUM_THREADS='1',
                                   **(env or {})))
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    return proc.stdout + proc.stderr


@pytest.fixture(scope='module')
def replay_data(repo_root, tmp_path_factory):
    """The replay written as an Argoverse 2 sensor log and converted by
    create_data.py av2 with its images (6 frames)."""
    pytest.importorskip('av2')
    base = tmp_path_factory.mktemp('av2_replay')
    sensor_root = str(base / 'av2')
    out = _run(repo_root, 'tools/create_data.py', 'av2-replay', '--log',
               _fixture_log(repo_root), '--out', sensor_root, '--layout',
               'av2', '--image-scale', '0.03')
    assert f'written: {sensor_root}/val/{LOG_ID}' in out
    data = str(base / 'data')
    out = _run(repo_root, 'tools/create_data.py', 'av2', '--root',
               sensor_root, '--out', data, '--max-frames', '6')
    assert 'val: 1 logs, 6 frames (0 discarded' in out
    return data


def test_the_replay_runs_the_real_path_end_to_end(repo_root, replay_data,
                                                  tmp_path):
    """The converted replay labelled by IPM at the recorded ego height and
    trained on by the tiny MapQR."""
    data = replay_data
    with open(osp.join(data, 'infos', 'val.json')) as f:
        cam = json.load(f)['frames'][0]['cams'][0]
    assert osp.islink(osp.join(data, cam['image']))  # the rendered JPEG
    with open(osp.join(data, 'meta.json')) as f:
        ego_height = json.load(f)['ego_height']
    labels = []
    for extra in ([], ['--ground-height', str(-ego_height)]):
        labels.append(str(tmp_path / f'ipm{len(labels)}.json'))
        _run(repo_root, 'tools/make_labels.py', 'ipm', '--data', data,
             '--split', 'val', '--out', labels[-1], '--quiet', *extra)
    sets = [load_map_json(path).samples for path in labels]
    assert list(sets[0]) == list(sets[1]) and len(sets[0]) == 6
    for token, sample in sets[0].items():
        assert len(sample) and all(
            np.array_equal(a, b) for a, b in zip(sample.polylines,
                                                 sets[1][token].polylines))
    work = str(tmp_path / 'work')
    options = [f'train_dataloader.dataset.data_root={data}',
               'train_dataloader.dataset.split=val',
               f'train_dataloader.dataset.label_file={data}/gt/val.json',
               f'val_dataloader.dataset.data_root={data}',
               f'val_evaluator.gt_file={data}/gt/val.json',
               'model.bev_encoder.bev_size=(10,20)']
    out = _run(repo_root, 'tools/train.py',
               'tests/tools/configs/mapqr_tiny_av2_gt.py', '--work-dir', work,
               '--cfg-options', *options)
    assert 'chamfer/3d/mAP' in out
    assert osp.isfile(osp.join(work, 'epoch_1.pth'))


def test_maprf_av2_runs_on_the_converted_replay(repo_root, replay_data,
                                                tmp_path):
    """configs/maprf_av2.py, with the tiny model, the replay's image size,
    one epoch a round and one round: IPM labels made on first use, round 0,
    a self-training round through the real converter's data root, behind
    the GT firewall. The run reads a copy of the data root without its gt/
    folder, and in its process every read of that folder and every GT
    producer (the AV2 map extractor among them) raises and is logged
    (tests/tools/firewall/): the weak labels, the training and the round
    have the 2D labels alone. Validation reads the val GT of the original
    data root, named only by ``val_evaluator.gt_file``."""
    from mmengine.config import Config
    data = replay_data
    weak = str(tmp_path / 'weak_root')
    shutil.copytree(data, weak, ignore=shutil.ignore_patterns('gt'))
    assert not osp.exists(osp.join(weak, 'gt'))
    cfg = Config.fromfile(osp.join(repo_root, 'configs', 'maprf_av2.py'))
    tiny = Config.fromfile(osp.join(repo_root, 'tests', 'tools', 'configs',
                                    'mapqr_tiny_av2_gt.py'))
    for key in ('model', 'find_unused_parameters', 'train_dataloader',
                'val_dataloader', 'test_dataloader'):
        cfg[key] = tiny[key]
    config = str(tmp_path / 'maprf_av2_tiny.py')
    cfg.dump(config)
    work = str(tmp_path / 'work')
    labels = f'{tmp_path}/ipm_elevation_val.json'
    log = str(tmp_path / 'firewall.log')
    firewall = dict(MAPRF_FIREWALL_LOG=log,
                    MAPRF_FIREWALL_GT=osp.join(weak, 'gt'),
                    PYTHONPATH=os.pathsep.join(
                        [FIREWALL, os.environ.get('PYTHONPATH', '')]))
    # the firewall is in place: the copy's GT folder cannot be read
    proc = subprocess.run(
        [sys.executable, '-c', f'open({osp.join(weak, "gt", "val.json")!r})'],
        capture_output=True, text=True, cwd=repo_root,
        env=dict(os.environ, **firewall))
    assert proc.returncode != 0 and 'GT firewall: open(' in proc.stderr
    os.remove(log)
    out = _run(repo_root, 'tools/train.py', config, '--work-dir', work,
               '--cfg-options', f'train_dataloader.dataset.data_root={weak}',
               'train_dataloader.dataset.split=val',
               f'train_dataloader.dataset.label_file={labels}',
               'train_dataloader.dataset.supervised=False',
               f'val_dataloader.dataset.data_root={weak}',
               f'val_evaluator.gt_file={data}/gt/val.json',
               'model.bev_encoder.bev_size=(10,20)',
               'custom_hooks.0.rounds=1', 'custom_hooks.0.first_epochs=1',
               'train_cfg.max_epochs=2', 'train_cfg.val_interval=1',
               'self_training.rays.labelled=64',
               'self_training.rays.background=64',
               'self_training.nerf_train.batch_frames=2',
               'self_training.nerf_train.epochs=1.0',
               'self_training.nerf.encoding.bands=2',
               'self_training.labeler.max_rays=128',
               'self_training.matcher.min_score=0.0',
               'self_training.matcher.max_geometric_cost=100.0',
               env=firewall)
    assert not osp.exists(log)  # nothing asked for the GT
    assert 'Making the label set' in out
    ipm = load_map_json(labels)
    assert ipm.meta['label_set'] == 'ipm' and len(ipm.samples) == 6
    with open(osp.join(work, 'self_training', 'report.json')) as f:
        rounds = json.load(f)['rounds']
    assert [r['round'] for r in rounds] == [0, 1]
    assert all('3d' in r['val'] for r in rounds)  # validated on the val GT
    pseudo = load_map_json(osp.join(work, rounds[1]['label_set']))
    assert pseudo.meta['label_set'] == 'nerf' and len(pseudo.samples) == 6
