"""Text tables of Chamfer-AP results."""
from .functional import ChamferAPResult

__all__ = ['format_ap_table']


def format_ap_table(result: ChamferAPResult, title: str = '') -> str:
    """A per-class table: GT and prediction counts, AP per threshold and
    the class AP, then the mAP.

    Args:
        result (ChamferAPResult): an evaluation.
        title (str): a first line, e.g. ``'Chamfer AP (3D)'``.

    Returns:
        str: the table, lines joined by newlines.
    """
    thresholds = [f'{t}' for t in result.settings['thresholds']]
    header = ['class', 'gts', 'preds'] + [f'AP@{t}' for t in thresholds
                                          ] + ['AP']
    rows = [header]
    for name, per_threshold in result.AP.items():
        rows.append([
            name,
            str(result.counts[name]['gt']),
            str(result.counts[name]['pred'])
        ] + [f'{per_threshold[t]:.4f}' for t in thresholds] +
                    [f'{result.class_AP[name]:.4f}'])
    rows.append(['mAP', '', ''] + [''] * len(thresholds) +
                [f'{result.mAP:.4f}'])
    widths = [max(len(r[i]) for r in rows) for i in range(len(header))]
    line = '-+-'.join('-' * w for w in widths)
    text = [title] if title else []
    for i, row in enumerate(rows):
        if i in (1, len(rows) - 1):
            text.append(line)
        text.append(' | '.join(
            cell.ljust(w) if j == 0 else cell.rjust(w)
            for j, (cell, w) in enumerate(zip(row, widths))))
    return '\n'.join(text)
