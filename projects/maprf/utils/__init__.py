from .fileio import atomic_write, dump_json_atomic, file_digest, read_json
from .image_io import read_image
from .path_names import check_path_name
from .runner_cli import add_runner_arguments, load_runner_config
from .shared_work import (process_rank, run_shares, scene_workers,
                          share_items, wait_until)
from .thread_governor import ThreadGovernor, governed
from .weak_supervision import active_weak_supervision, weak_supervision

__all__ = [
    'atomic_write', 'dump_json_atomic', 'file_digest', 'read_json',
    'read_image',
    'check_path_name', 'add_runner_arguments', 'load_runner_config',
    'process_rank', 'run_shares', 'scene_workers', 'share_items',
    'wait_until',
    'ThreadGovernor', 'governed',
    'active_weak_supervision', 'weak_supervision'
]
