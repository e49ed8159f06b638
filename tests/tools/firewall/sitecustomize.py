"""The GT firewall, installed in a subprocess by the firewall tests (this
folder on PYTHONPATH, ``MAPRF_FIREWALL_GT`` the data root's moved-away
``gt/`` folder, ``MAPRF_FIREWALL_LOG`` a file). Everything that could
reach the 3D GT raises, and writes what it was asked into the log first
(so a caller that swallows the error is still caught):

- every read of that folder, by any reader: an audit hook on the
  interpreter's ``open`` event (``open``, ``io.open``, ``os.open``,
  ``pathlib``, ``np.load``, ``json``, the images' reads), on listing it
  (``os.listdir``, ``os.scandir``, ``glob``) and on copying it; and
  OpenCV's own file readers;
- every function and class of the GT producers (the data preparation:
  the synthetic world builder, the road layout, terrain and surface, the
  converters, the Argoverse 2 and nuScenes map readers; and the
  analysis package), but what a training run calls to check an existing
  data root's settings (:data:`ALLOWED`).

Each process that installs it appends its pid and rank (``RANK``, '-'
outside a process group) to ``LOG + '.installed'``, so a test sees that
every process of a run was behind it.
"""
import builtins
import importlib
import inspect
import os
import os.path as osp
import pkgutil
import sys

GT = os.environ.get('MAPRF_FIREWALL_GT')
LOG = os.environ.get('MAPRF_FIREWALL_LOG')
#: the GT-producing packages, patched whole
PRODUCERS = ('projects.maprf.data_preparation', 'projects.maprf.analysis')
#: what a training run calls there with an existing data root: checking
#: that a config's world settings are the root's
ALLOWED = {
    'projects.maprf.data_preparation.data_root_preparation': None,
    'projects.maprf.data_preparation.converters.settings': None,
    'projects.maprf.data_preparation.synthetic.create': {'synthetic_meta'},
    'projects.maprf.data_preparation.synthetic.scene': {'WorldSettings'},
    'projects.maprf.data_preparation.synthetic.road_features': {
        'RoadFeatures'},
}
#: audit events whose first argument is a path that is read or listed
EVENTS = ('open', 'os.listdir', 'os.scandir', 'glob.glob', 'glob.glob/2',
          'shutil.copyfile', 'shutil.copytree', 'shutil.make_archive',
          'os.rename', 'os.link', 'os.symlink')


def _tripped(what):
    with _open(LOG, 'a') as f:
        f.write(f'{what}\n')
    raise RuntimeError(f'GT firewall: {what}')


def _under_gt(path):
    try:
        path = os.fsdecode(path)
    except TypeError:  # a file descriptor
        return False
    path = osp.realpath(path)
    return path == GT or path.startswith(GT + os.sep)


def _audit(event, args):
    if event in EVENTS and args and args[0] is not None and _under_gt(
            args[0]):
        _tripped(f'{event}({args[0]})')


def _guard_opencv():
    try:
        import cv2
    except ImportError:
        return
    for name in ('imread', 'imreadmulti', 'VideoCapture'):
        reader = getattr(cv2, name, None)
        if reader is None:
            continue

        def guarded(path, *args, _reader=reader, _name=name, **kwargs):
            if isinstance(path, (str, bytes, os.PathLike)) and _under_gt(
                    path):
                _tripped(f'cv2.{_name}({path})')
            return _reader(path, *args, **kwargs)
        setattr(cv2, name, guarded)


def _allowed(module, name):
    allowed = ALLOWED.get(module, set())
    return allowed is None or name in allowed


def _producers():
    """Every function and class defined in the producer packages (their
    modules all imported), but :data:`ALLOWED`."""
    found = []
    for package in PRODUCERS:
        root = importlib.import_module(package)
        for info in pkgutil.walk_packages(root.__path__, f'{package}.'):
            importlib.import_module(info.name)
    for module in list(sys.modules.values()):
        name = getattr(module, '__name__', '')
        if not name.startswith(PRODUCERS):
            continue
        for key, value in vars(module).items():
            if (inspect.isfunction(value) or inspect.isclass(value)) and (
                    value.__module__ == name) and not _allowed(name, key):
                found.append(value)
    return found


def _refuse_class(cls, what):
    """Makes a producer class raise when made, and its class and static
    methods when called."""
    def refuse(*args, _name=what, **kwargs):
        _tripped(_name)
    cls.__init__ = refuse
    for key, value in list(vars(cls).items()):
        if isinstance(value, (classmethod, staticmethod)):
            setattr(cls, key, type(value)(
                lambda *a, _name=f'{what}.{key}', **k: _tripped(_name)))


def _install():
    import projects.maprf  # noqa: F401 (every module the tools use)
    replacements = {}  # id of a function -> it (kept alive) and its stand-in
    for producer in _producers():
        what = f'{producer.__module__}.{producer.__qualname__}'
        if inspect.isclass(producer):
            if not issubclass(producer, BaseException):
                _refuse_class(producer, what)
            continue

        def raising(*args, _name=what, **kwargs):
            _tripped(_name)
        replacements[id(producer)] = producer, raising
    # every module's name for them (``from ... import`` copies)
    for module in list(sys.modules.values()):
        if not getattr(module, '__name__', '').startswith('projects'):
            continue
        for name, value in list(vars(module).items()):
            if id(value) in replacements:
                setattr(module, name, replacements[id(value)][1])
    _guard_opencv()
    sys.addaudithook(_audit)
    with _open(LOG + '.installed', 'a') as f:
        f.write(f'{os.getpid()} {os.environ.get("RANK", "-")}\n')


_open = builtins.open
if GT and LOG:
    GT = osp.realpath(GT)
    _install()
