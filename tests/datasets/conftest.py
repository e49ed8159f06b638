"""The real Argoverse 2 fixture log as a dataset root: ``ROOT/val/<log>``
(symlinks into the read-only fixture)."""
import os
import os.path as osp

import pytest

REPO = osp.dirname(osp.dirname(osp.dirname(osp.abspath(__file__))))
LOG_ID = '7fab2350-7eaf-3b7e-a39d-6937a4c1bede'
# the shared fixture has two LiDAR sweeps; the repository's copy has none
_SOURCES = (osp.join(REPO, '..', 'shared', 'data', 'real', 'av2', 'sensor',
                     'val', LOG_ID),
            osp.join(REPO, 'tests', 'data', 'av2', LOG_ID))


@pytest.fixture(scope='session')
def av2_log():
    """(folder, has_lidar): the fixture log, and whether it has sweeps."""
    for source in _SOURCES:
        if osp.isdir(source):
            return (osp.abspath(source),
                    osp.isdir(osp.join(source, 'sensors', 'lidar')))
    pytest.skip('no Argoverse 2 fixture log')


@pytest.fixture(scope='session')
def av2_root(tmp_path_factory, av2_log):
    """(root, has_lidar): a dataset root with the fixture log in val/."""
    pytest.importorskip('av2')
    source, has_lidar = av2_log
    root = tmp_path_factory.mktemp('av2_root')
    os.makedirs(root / 'val')
    os.symlink(source, root / 'val' / LOG_ID)
    return str(root), has_lidar
