from .fileio import atomic_write, dump_json_atomic
from .image_io import read_image
from .runner_cli import add_runner_arguments, load_runner_config

__all__ = [
    'atomic_write', 'dump_json_atomic', 'read_image', 'add_runner_arguments',
    'load_runner_config'
]
