"""The learning curve of a training run, from its mmengine log: Chamfer
mAP (BEV and 3D) at each validation against the training minutes so far.

    python tools/train_curve.py WORK_DIR/<timestamp>/<timestamp>.log

(or a saved console log: ``--year`` then gives the year it omits).
Training minutes run from the start of the training loop ("Checkpoints
will be saved") to the end of each validated epoch (its last logged
iteration), minus the time spent in the validation passes before it.
Prints one JSON line per validation.
"""
import argparse
import datetime
import json
import re
import sys

_STAMP = re.compile(r'^(?:(\d{4})/)?(\d\d/\d\d \d\d:\d\d:\d\d) - mmengine')
_EPOCH_END = re.compile(r'Epoch\(train\)\s+\[(\d+)\]\[\s*(\d+)/(\d+)\]')
_VAL = re.compile(r'Epoch\(val\)\s+\[(\d+)\]\[\s*(\d+)/(\d+)\].*'
                  r'chamfer/bev/mAP: ([0-9.]+).*chamfer/3d/mAP: ([0-9.]+)')


def learning_curve(lines, year: int) -> list:
    """Validations of a log as dicts (epoch, minutes, mAP_bev, mAP_3d).

    Args:
        lines (Iterable[str]): the log's lines.
        year (int): the year of the run, for console logs (which omit
            it).
    """
    start, epoch_end, val_seconds, curve = None, {}, 0.0, []
    for line in lines:
        stamp = _STAMP.match(line)
        if stamp is None:
            continue
        time = datetime.datetime.strptime(
            f'{stamp.group(1) or year}/{stamp.group(2)}', '%Y/%m/%d %H:%M:%S')
        if start is None and 'Checkpoints will be saved' in line:
            start = time
        end = _EPOCH_END.search(line)
        if end:  # the last logged iteration stands for the epoch's end
            epoch_end[int(end.group(1))] = time
        val = _VAL.search(line)
        if val and start is not None:
            epoch = int(val.group(1))
            trained = (epoch_end[epoch] - start).total_seconds()
            curve.append(dict(epoch=epoch,
                              minutes=round((trained - val_seconds) / 60, 2),
                              mAP_bev=float(val.group(4)),
                              mAP_3d=float(val.group(5))))
            val_seconds += (time - epoch_end[epoch]).total_seconds()
    return curve


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('log', help='an mmengine text log')
    parser.add_argument('--year', type=int,
                        default=datetime.date.today().year)
    args = parser.parse_args(argv)
    try:
        with open(args.log, encoding='utf-8', errors='replace') as f:
            curve = learning_curve(f.read().replace('\r', '\n')
                                   .splitlines(), args.year)
    except FileNotFoundError:
        sys.exit(f'error: no such log: {args.log}')
    if not curve:
        sys.exit(f'error: {args.log} has no validation with Chamfer mAP')
    for point in curve:
        print(json.dumps(point))


if __name__ == '__main__':
    main()
