"""tools/world_ablation.py: each variant's options point both loaders and
the evaluator at the variant's own world, with its features off and the
schedule shortened, and the variants are the ones asked for."""
import argparse
import os.path as osp
import sys

import pytest

from projects.maprf.data_preparation.synthetic import WorldSettings
from projects.maprf.utils import add_runner_arguments, load_runner_config

sys.path.insert(0, osp.join(osp.dirname(__file__), '..', '..', 'tools'))
from world_ablation import FEATURES, cfg_options, variants  # noqa: E402

CONFIG = 'configs/mapqr/mapqr_tiny_synthetic_gt.py'


def _config(options):
    parser = argparse.ArgumentParser()
    add_runner_arguments(parser)
    return load_runner_config(parser.parse_args(
        [CONFIG, '--cfg-options', *options]))


def test_a_variant_trains_and_validates_on_its_own_world():
    cfg = _config(cfg_options('/r/no_medians', dict(medians=False),
                              ['frames=20'], 20, 8, 4))
    for loader in (cfg.train_dataloader, cfg.val_dataloader):
        dataset = loader.dataset
        assert dataset.data_root == '/r/no_medians'
        assert dataset.scenes == dict(train=20, val=8)
        settings = WorldSettings(**dataset.world)
        assert settings.features == dict(medians=False)
        assert settings.frames == 20
    assert (cfg.train_dataloader.dataset.label_file
            == '/r/no_medians/gt/train.json')
    assert cfg.val_evaluator.gt_file == '/r/no_medians/gt/val.json'
    assert cfg.train_cfg.max_epochs == cfg.train_cfg.val_interval == 4
    assert cfg.param_scheduler[1].end == cfg.param_scheduler[1].T_max == 4


def test_variants_are_each_feature_off_in_turn():
    table = dict(variants(['all_on', 'all_off'] +
                          [f'no_{f}' for f in FEATURES]))
    assert table['all_on'] == {}
    assert table['all_off'] == {f: False for f in FEATURES}
    assert all(table[f'no_{f}'] == {f: False} for f in FEATURES)
    with pytest.raises(SystemExit, match='no_kerbs'):
        variants(['no_kerbs'])
