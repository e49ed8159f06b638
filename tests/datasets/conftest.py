"""The real Argoverse 2 fixture log as a dataset root: ``ROOT/val/<log>``
(symlinks into the read-only fixture)."""
import os
import os.path as osp

import pytest

REPO = osp.dirname(osp.dirname(osp.dirname(osp.abspath(__file__))))
LOG_ID = '7fab2350-7eaf-3b7e-a39d-6937a4c1bede'
#: the real fixture log with its two LiDAR sweeps (tests/data/av2/README.md)
SOURCE = osp.join(REPO, 'tests', 'data', 'av2', LOG_ID)


@pytest.fixture(scope='session')
def av2_log():
    """The fixture log's folder."""
    return SOURCE


@pytest.fixture(scope='session')
def av2_root(tmp_path_factory, av2_log):
    """A dataset root with the fixture log in val/ (a symlink)."""
    pytest.importorskip('av2')
    root = tmp_path_factory.mktemp('av2_root')
    os.makedirs(root / 'val')
    os.symlink(av2_log, root / 'val' / LOG_ID)
    return str(root)
