"""Kill points for the resume tests (tests/tools/test_train_maprf.py): with
this folder on PYTHONPATH and ``MAPRF_KILL_AT`` set, the process kills
itself (SIGKILL: no clean-up runs) inside a self-training stage:
``predict`` and ``nerf`` once the stage's work is done but before its
output is recorded, ``label`` after the first scene's labels are kept (by
the process or one of its scene workers, which then kills the process
it was forked from, as a user's kill would)."""
import os
import signal

KILL_AT = os.environ.get('MAPRF_KILL_AT')
#: the process the tool started as (scene workers are forked from it)
MAIN = os.getpid()


def _die():
    os.kill(MAIN, signal.SIGKILL)
    os.kill(os.getpid(), signal.SIGKILL)


def _after(function):
    def wrapped(*args, **kwargs):
        function(*args, **kwargs)
        _die()
    return wrapped


def _install():
    from projects.maprf.label_generators import label_set_writer
    from projects.maprf.self_training import self_training_round as rounds
    if KILL_AT == 'predict':
        rounds.predict_split = _after(rounds.predict_split)
    elif KILL_AT == 'nerf':
        rounds.train_nerf = _after(rounds.train_nerf)
    elif KILL_AT == 'label':
        label_set_writer.LabelSetWriter.add = _after(
            label_set_writer.LabelSetWriter.add)
    else:
        raise ValueError(f'MAPRF_KILL_AT={KILL_AT!r}: predict, nerf or '
                         'label')


if KILL_AT:
    _install()
