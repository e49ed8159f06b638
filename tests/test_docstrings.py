"""Docstrings and signatures agree: every argument an ``Args:`` section
names exists, and every parameter of a documented callable is named."""
import importlib
import inspect
import pkgutil
import re

import projects.maprf

ARG = re.compile(r'^\s+(\*{0,2}\w+)(?: \(.*\))?:')


def documented_args(doc):
    names, inside, indent = [], False, None
    for line in doc.splitlines():
        stripped = line.strip()
        if stripped in ('Args:', 'Arguments:'):
            inside, indent = True, None
            continue
        if not inside:
            continue
        if stripped and not line.startswith(' ' * 4) or stripped.endswith(
                ':') and stripped[:-1] in ('Returns', 'Raises', 'Yields',
                                           'Examples', 'Attributes'):
            break
        current = len(line) - len(line.lstrip())
        match = ARG.match(line)
        if match and (indent is None or current == indent):
            indent = current
            names.append(match.group(1).lstrip('*'))
    return names


def callables():
    for info in pkgutil.walk_packages(projects.maprf.__path__,
                                      'projects.maprf.'):
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if getattr(obj, '__module__', None) != module.__name__:
                continue
            if inspect.isfunction(obj):
                yield f'{module.__name__}.{name}', obj, obj.__doc__
            elif inspect.isclass(obj):
                yield (f'{module.__name__}.{name}', obj.__init__,
                       obj.__doc__)
                for meth_name, meth in vars(obj).items():
                    if inspect.isfunction(meth) and meth_name != '__init__':
                        yield (f'{module.__name__}.{name}.{meth_name}', meth,
                               meth.__doc__)


def test_args_sections_match_signatures():
    problems, checked = [], 0
    for name, func, doc in callables():
        if not doc or 'Args:' not in doc:
            continue
        parameters = inspect.signature(func).parameters.values()
        # *args, **kwargs and mmengine's init_cfg may be documented or not
        optional = {p.name for p in parameters
                    if p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD)}
        optional.add('init_cfg')
        documented = [a for a in documented_args(doc) if a not in optional]
        params = [p.name for p in parameters
                  if p.name not in ('self', 'cls') and p.name not in optional]
        checked += 1
        if sorted(documented) != sorted(params):
            problems.append(f'{name}: documents {documented}, takes {params}')
    assert checked > 10
    assert not problems, '\n'.join(problems)
