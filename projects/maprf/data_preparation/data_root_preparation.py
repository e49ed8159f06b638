"""Making a config's data roots before training: the synthetic world of
every ``SyntheticMapDataset`` the config's loaders name, generated (or
finished) where its splits' info files are missing, and checked against
the settings it was made with. The runtime datasets only read their root;
``tools/train.py`` and the round tools call this first."""
import os.path as osp
from typing import List

from mmengine.logging import print_log

from ..datasets import SyntheticMapDataset
from ..utils import process_rank, scene_workers
from .converters import check_settings
from .synthetic import WorldSettings, create_synthetic, synthetic_meta

__all__ = ['prepare_data_roots', 'prepare_synthetic']

_LOADERS = ('train_dataloader', 'val_dataloader', 'test_dataloader')


def prepare_synthetic(dataset_cfg, workers: int = 1) -> bool:
    """Makes (or finishes) the synthetic world of one dataset config.

    Args:
        dataset_cfg (dict): a ``SyntheticMapDataset`` config: ``data_root``,
            ``world`` (:class:`WorldSettings` fields), ``scenes`` and
            ``seed``.
        workers (int): processes of a single process's generation.

    Returns:
        bool: whether anything was generated now.

    Raises:
        ValueError: bad world settings, or a data root made with others
            (naming its ``meta.json``).
    """
    root = dataset_cfg.get('data_root', SyntheticMapDataset.DATA_ROOT)
    scenes = dict(dataset_cfg.get('scenes') or SyntheticMapDataset.SCENES)
    seed = dataset_cfg.get('seed', 0)
    settings = WorldSettings(**dict(dataset_cfg.get('world') or {}))
    check_settings(root, synthetic_meta(settings, scenes, seed))
    if all(osp.isfile(osp.join(root, 'infos', f'{split}.json'))
           for split in scenes):
        return False
    # before or inside a process group, shared by scene: no process waits
    # at a barrier while others generate
    rank, world_size = process_rank()
    print_log(f'Generating the synthetic world in {root} (first use, '
              f'process {rank} of {world_size}, {workers} worker(s)): '
              f'{scenes}', logger='current')
    create_synthetic(root, settings, scenes, seed, progress=rank == 0,
                     rank=rank, world_size=world_size, workers=workers)
    return True


def prepare_data_roots(cfg) -> List[str]:
    """Makes every data root a config's loaders need that a preparer here
    can make (the synthetic world), once per root.

    Args:
        cfg (Config): a training or test config (its ``scene_workers``
            share a single process's generation, :func:`scene_workers`).

    Returns:
        list[str]: the roots generated now.
    """
    workers = scene_workers(cfg.get('scene_workers'))
    made, seen = [], set()
    for key in _LOADERS:
        loader = cfg.get(key)
        dataset = (loader or {}).get('dataset') or {}
        if dataset.get('type') != 'SyntheticMapDataset':
            continue
        root = dataset.get('data_root', SyntheticMapDataset.DATA_ROOT)
        if root in seen:
            continue
        seen.add(root)
        if prepare_synthetic(dataset, workers):
            made.append(root)
    return made
