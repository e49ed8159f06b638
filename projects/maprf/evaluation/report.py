"""Text tables of Chamfer-AP results and element distances."""
from .functional import ChamferAPResult, ElementDistances

__all__ = ['format_ap_table', 'format_distance_table']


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
    return _table(rows, title, rules=(1, len(rows) - 1))


def format_distance_table(distances: ElementDistances,
                          thresholds=(0.5, 1.0, 1.5), title: str = '') -> str:
    """A per-class table of :meth:`ElementDistances.summary`: elements,
    their median distance to the nearest GT element of their class and
    the shares within each threshold; GT elements and the shares within
    each threshold of an element.

    Args:
        distances (ElementDistances): the distances of a set.
        thresholds (Sequence[float]): metres.
        title (str): a first line.

    Returns:
        str: the table, lines joined by newlines.
    """
    names = [f'{t}' for t in thresholds]
    header = (['class', 'elements', 'median m'] +
              [f'<={t} m' for t in names] + ['gts'] +
              [f'covered {t}' for t in names])

    def shares(values):
        return ([f'{100 * values[t]:.0f}%' for t in names] if values else
                ['-'] * len(names))

    rows = [header]
    for name, s in distances.summary(thresholds).items():
        median = '-' if s['median'] is None else f"{s['median']:.2f}"
        rows.append([name, str(s['elements']), median] +
                    shares(s['within']) + [str(s['gts'])] +
                    shares(s['covered']))
    return _table(rows, title, rules=(1, ))


def _table(rows, title, rules):
    """Rows of cells as aligned text (first column left), a rule above
    each row index in ``rules``."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    line = '-+-'.join('-' * w for w in widths)
    text = [title] if title else []
    for i, row in enumerate(rows):
        if i in rules:
            text.append(line)
        text.append(' | '.join(
            cell.ljust(w) if j == 0 else cell.rjust(w)
            for j, (cell, w) in enumerate(zip(row, widths))))
    return '\n'.join(text)
