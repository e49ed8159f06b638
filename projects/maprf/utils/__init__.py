from .fileio import atomic_write, dump_json_atomic
from .runner_cli import add_runner_arguments, load_runner_config

__all__ = [
    'atomic_write', 'dump_json_atomic', 'add_runner_arguments',
    'load_runner_config'
]
