"""The report of a self-training run: ``report.json``, ``report.md`` (the
table) and ``curves.png`` (label and model mAP per round, the paper's
Fig. 4), all in ``WORK_DIR/self_training/`` and written atomically.

``report.json`` holds one entry per finished round::

    {"rounds": [{"round": 0, "label_set": PATH, "checkpoint": PATH,
                 "val": {"bev": {"mAP": x, "AP": {cls: x}}, "3d": {...}},
                 "label_quality": null or the same shape,
                 "seconds": {stage: s}}, ...]}

with paths relative to the work dir. Label quality (the round's training
label set against the training split's GT, :func:`label_quality` of the
evaluation) is measured only where the hook names an analysis GT file,
after the round: no stage of a round reads it.
"""
import os.path as osp
from typing import Dict, List, Optional, Sequence

from ..structures import MAP_CLASSES
from ..utils import atomic_write, dump_json_atomic, read_json
from ..visualization import draw_round_curves

__all__ = ['load_report', 'val_scores', 'write_report']

_SPACES = ('bev', '3d')


def val_scores(metrics: Dict[str, float], classes: Sequence[str] = MAP_CLASSES,
               prefix: str = 'chamfer') -> dict:
    """A validation's Chamfer AP in the report's shape.

    Args:
        metrics (dict): ``ChamferAPMetric``'s keys, e.g.
            ``'chamfer/3d/mAP'``, ``'chamfer/3d/divider_AP'``.
        classes (Sequence[str]): class names.
        prefix (str): the metric's key prefix.

    Returns:
        dict: ``{space: {'mAP': x, 'AP': {class: x}}}`` for each space
        (``bev``, ``3d``) the metrics have.
    """
    scores = {}
    for space in _SPACES:
        key = f'{prefix}/{space}/mAP'
        if key in metrics:
            scores[space] = dict(
                mAP=float(metrics[key]),
                AP={name: float(metrics[f'{prefix}/{space}/{name}_AP'])
                    for name in classes})
    return scores


def load_report(path: str) -> List[dict]:
    """The rounds of an existing ``report.json`` ([] where there is none).
    """
    if not osp.isfile(path):
        return []
    return read_json(path, 'the self-training report')['rounds']


def _cell(scores: Optional[dict], space: str) -> str:
    if not scores or space not in scores:
        return '-'
    return f'{scores[space]["mAP"]:.3f}'


def _markdown(rounds: Sequence[dict]) -> str:
    classes = next((list(r['val']['3d']['AP']) for r in rounds
                    if r.get('val') and '3d' in r['val']), list(MAP_CLASSES))
    header = (['round', 'val 3D', 'val BEV'] + [f'val {c}' for c in classes]
              + ['labels 3D', 'labels BEV', 'seconds'])
    lines = ['| ' + ' | '.join(header) + ' |',
             '|' + '---|' * len(header)]
    for entry in rounds:
        val = entry.get('val') or {}
        per_class = [f'{val["3d"]["AP"][c]:.3f}' if '3d' in val else '-'
                     for c in classes]
        seconds = ', '.join(f'{k} {v:.0f}' for k, v in
                            entry.get('seconds', {}).items())
        lines.append('| ' + ' | '.join(
            [str(entry['round']), _cell(val, '3d'), _cell(val, 'bev')]
            + per_class + [_cell(entry.get('label_quality'), '3d'),
                           _cell(entry.get('label_quality'), 'bev'),
                           seconds or '-']) + ' |')
    return ('# Self-training\n\nValidation Chamfer AP of each round\'s map '
            'model; the quality of the label set it trained on, where the '
            'config names an analysis GT file; wall time per stage.\n\n'
            + '\n'.join(lines) + '\n')


def write_report(folder: str, rounds: Sequence[dict]) -> None:
    """Writes ``report.json``, ``report.md`` and ``curves.png``.

    Args:
        folder (str): ``WORK_DIR/self_training``.
        rounds (Sequence[dict]): the finished rounds' entries.
    """
    dump_json_atomic(dict(rounds=list(rounds)),
                     osp.join(folder, 'report.json'), indent=1)
    with atomic_write(osp.join(folder, 'report.md')) as f:
        f.write(_markdown(rounds))
    draw_round_curves(rounds, osp.join(folder, 'curves.png'))
