"""A test-only hook: what each process of a distributed run trained on, and
the weights it ended with, written to the work dir for the test to compare.

A config imports it with ``custom_imports`` (the folder ``tests/`` on
``PYTHONPATH``) and lists ``dict(type='RankRecordHook')`` in
``custom_hooks``; see ``tests/tools/configs/toy_cpu_rank_record.py``.
"""
import hashlib
import os.path as osp

from mmengine.dist import get_rank
from mmengine.hooks import Hook
from mmengine.model import is_model_wrapper

from projects.maprf.registry import HOOKS
from projects.maprf.utils import dump_json_atomic

__all__ = ['RankRecordHook', 'state_dict_digest', 'record_file']


def state_dict_digest(state_dict) -> str:
    """SHA-256 of a state dict: its keys in sorted order, each with its
    tensor's dtype, shape and bytes.

    Args:
        state_dict (dict[str, Tensor]): e.g. ``model.state_dict()`` or a
            checkpoint's ``state_dict``.

    Returns:
        str: the hex digest; equal digests mean bit-identical weights.
    """
    digest = hashlib.sha256()
    for key in sorted(state_dict):
        tensor = state_dict[key].detach().cpu().contiguous()
        digest.update(f'{key}:{tensor.dtype}:{tuple(tensor.shape)}'.encode())
        digest.update(tensor.numpy().tobytes())
    return digest.hexdigest()


def record_file(work_dir: str, rank: int) -> str:
    """The record of process ``rank``: ``work_dir/frames_rank<rank>.json``."""
    return osp.join(work_dir, f'frames_rank{rank}.json')


@HOOKS.register_module()
class RankRecordHook(Hook):
    """Records the frame tokens of every training batch this process ran,
    per epoch, and at the end of training the digest of its model's
    weights (:func:`state_dict_digest` of the unwrapped model), into
    :func:`record_file` (JSON, written atomically)::

        {"rank": 0, "frames": {"0": [token, ...], "1": [...]},
         "weights": "<sha256>"}

    Epochs are mmengine's 0-based ``runner.epoch``; a resumed run records
    only the epochs it ran. Batches must carry
    ``data_batch['data_samples']['token']`` (the toy dataset's).
    """

    priority = 'LOWEST'

    def before_train(self, runner) -> None:
        self._frames = {}

    def after_train_iter(self, runner, batch_idx, data_batch=None,
                         outputs=None) -> None:
        tokens = data_batch['data_samples']['token']
        self._frames.setdefault(str(runner.epoch), []).extend(tokens)

    def after_train(self, runner) -> None:
        model = runner.model.module if is_model_wrapper(
            runner.model) else runner.model
        rank = get_rank()
        dump_json_atomic(
            dict(rank=rank, frames=self._frames,
                 weights=state_dict_digest(model.state_dict())),
            record_file(runner.work_dir, rank))
