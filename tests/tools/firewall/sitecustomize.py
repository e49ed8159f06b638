"""The GT firewall, installed in a subprocess by tests/tools/test_firewall.py
(this folder on PYTHONPATH, ``MAPRF_FIREWALL_GT`` the data root's moved-away
``gt/`` folder, ``MAPRF_FIREWALL_LOG`` a file): every producer of the 3D GT
(the synthetic world builder, the GT clipper, the Argoverse 2 and nuScenes
map extractors) and every reader of that folder (``load_map_json``, or any
``open``) raises, and writes what it was asked into the log first (so a
caller that swallows the error is still caught)."""
import builtins
import os
import os.path as osp
import sys

GT = os.environ.get('MAPRF_FIREWALL_GT')
LOG = os.environ.get('MAPRF_FIREWALL_LOG')


def _tripped(what):
    with _open(LOG, 'a') as f:
        f.write(f'{what}\n')
    raise RuntimeError(f'GT firewall: {what}')


def _under_gt(path):
    try:
        path = osp.realpath(os.fspath(path))
    except TypeError:  # a file descriptor
        return False
    return path == GT or path.startswith(GT + os.sep)


def _guarded_open(file, *args, **kwargs):
    if _under_gt(file):
        _tripped(f'open({file})')
    return _open(file, *args, **kwargs)


def _install():
    import projects.maprf  # noqa: F401 (every module the tools use)
    from projects.maprf.data_preparation.av2 import map_extractor
    from projects.maprf.data_preparation.converters import world_element
    from projects.maprf.data_preparation.nuscenes import map_expansion
    from projects.maprf.data_preparation.synthetic import scene
    from projects.maprf.structures import map_json
    producers = [scene.build_scene, world_element.frame_elements,
                 map_extractor.log_map_elements,
                 map_expansion.scene_map_elements]
    replacements = {}  # id of the original -> its replacement
    for function in producers:
        def raising(*args, _name=function.__qualname__, **kwargs):
            _tripped(_name)
        replacements[id(function)] = raising
    reader = map_json.load_map_json

    def guarded_load(path, *args, **kwargs):
        if _under_gt(path):
            _tripped(f'load_map_json({path})')
        return reader(path, *args, **kwargs)

    replacements[id(reader)] = guarded_load
    # every module's name for them (``from ... import`` copies)
    for module in list(sys.modules.values()):
        if not getattr(module, '__name__', '').startswith('projects'):
            continue
        for name, value in list(vars(module).items()):
            if id(value) in replacements:
                setattr(module, name, replacements[id(value)])


_open = builtins.open
if GT and LOG:
    GT = osp.realpath(GT)
    builtins.open = _guarded_open
    _install()
