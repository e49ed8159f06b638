"""The floors of ``docs/architecture.md`` (section 1) hold: a module of
``projects/maprf/`` imports its own subpackage and floors below it, nothing
beside or above.

The floors are read from the doc's list "Who imports whom", so they live in
one place: whoever adds a subpackage writes it into the doc and this test
follows. A floor is a numbered item; its members are the backticked names
that lead the item, or, when none does, the names that lead its bullets.
Imports are read with :mod:`ast` from every file, so function-level (lazy)
imports and imports under ``if TYPE_CHECKING:`` count like any other: the
doc makes no exception for them. Imports across subfolders of one
subpackage are free, as the doc's notes on them say.
"""
import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = 'projects.maprf'
PACKAGE_ROOT = ROOT / 'projects' / 'maprf'
DOC = ROOT / 'docs' / 'architecture.md'
LIST = re.compile(r'### Who imports whom\n(.*?)\n#', re.S)
ITEM = re.compile(r'^(\d+)\. (.*?)(?=^\d+\. |\n\n|\Z)', re.S | re.M)
LEADING = re.compile(r'(?:`[^`]+`(?:,\s*|\s+and\s+)?)+')


def leading_names(text):
    """The backticked names at the start of ``text``, e.g. ``compat.py``
    and ``registry.py`` of "`compat.py`, `registry.py`: nothing"."""
    match = LEADING.match(text)
    return re.findall(r'`([^`]+)`', match.group()) if match else []


def doc_floors(text):
    """Floor of each subpackage (``'geometry/'``), top-level module
    (``'compat.py'``) and of the package's own ``'__init__.py'``, as the
    list "Who imports whom" of ``text`` (the architecture page) says.

    Raises:
        AssertionError: the list is missing, a floor names nothing, or a
            name is on two floors.
    """
    found = LIST.search(text)
    assert found, 'docs/architecture.md has no list "### Who imports whom"'
    floors = {}
    for number, body in ITEM.findall(found.group(1)):
        names = leading_names(body) or [
            name for bullet in re.findall(r'^\s+- (.*)', body, re.M)
            for name in leading_names(bullet)]
        assert names, (f'floor {number} of docs/architecture.md names no '
                       'subpackage: start the item, or each of its bullets, '
                       'with the backticked names')
        for name in names:
            unit = name.removeprefix('projects/maprf/')
            assert unit not in floors, f'{unit} is on two floors'
            floors[unit] = int(number)
    return floors


def units(root):
    """The subpackages (``'geometry/'``) and top-level modules
    (``'compat.py'``, ``'__init__.py'``) of the package folder ``root``."""
    return {f'{path.name}/' if path.is_dir() else path.name
            for path in root.iterdir()
            if path.suffix == '.py' or (path / '__init__.py').is_file()}


def floor_problems(root, floors):
    """What keeps ``floors`` (unit to floor) from covering the package
    folder ``root`` exactly: units on no floor, floors naming no unit."""
    present = units(root)
    return ([f'projects/maprf/{unit} is on no floor: add it to the list '
             '"Who imports whom" of docs/architecture.md, section 1'
             for unit in sorted(present - set(floors))] +
            [f'docs/architecture.md puts {unit} on floor {floors[unit]}, '
             'but projects/maprf/ has no such subpackage or module'
             for unit in sorted(set(floors) - present)])


def imported_modules(node, package):
    """The dotted modules an import statement ``node`` names, relative ones
    resolved against ``package`` (the parts of the importing file's
    package); a name imported from the top package counts as its own
    module, since it may be a subpackage."""
    if isinstance(node, ast.Import):
        return [alias.name for alias in node.names]
    base = package[:len(package) - node.level + 1] if node.level else []
    module = '.'.join(base + ([node.module] if node.module else []))
    if module == PACKAGE:
        return [f'{module}.{alias.name}' for alias in node.names]
    return [module]


def unit_of(module, root):
    """The unit (see :func:`units`) that a module of the package lands in;
    an attribute of the top package lands in its ``'__init__.py'``."""
    first = module[len(PACKAGE) + 1:].split('.')[0]
    if (root / f'{first}.py').is_file():
        return f'{first}.py'
    return f'{first}/' if first and (root / first).is_dir() else '__init__.py'


def package_imports(root):
    """Every import of the package by a module in the package folder
    ``root`` of :data:`PACKAGE`: (file relative to ``root``, line,
    importing unit, imported module, imported unit)."""
    found = []
    for path in sorted(root.rglob('*.py')):
        rel = path.relative_to(root)
        importer = f'{rel.parts[0]}/' if len(rel.parts) > 1 else rel.name
        package = PACKAGE.split('.') + list(rel.parts[:-1])
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            for module in imported_modules(node, package):
                if module == PACKAGE or module.startswith(f'{PACKAGE}.'):
                    found.append((rel.as_posix(), node.lineno, importer,
                                  module, unit_of(module, root)))
    return found


def upward_imports(root, floors):
    """One message per import, in the package folder ``root`` of
    :data:`PACKAGE`, of another unit that is not on a floor below the
    importer's (``floors``: unit to floor, covering ``root``)."""
    return [f'projects/maprf/{rel}:{line} imports {module}: {target} is on '
            f'floor {floors[target]}, {importer} on floor {floors[importer]};'
            ' a floor imports only floors below it'
            for rel, line, importer, module, target in package_imports(root)
            if target != importer and floors[target] >= floors[importer]]


def imports_of(root, walled):
    """One message per import of the unit ``walled`` (``'analysis/'``) by
    any other module of the package folder ``root``, its ``__init__.py``
    included."""
    return [f'projects/maprf/{rel}:{line} imports {module}: nothing of the '
            f'package imports {walled} (it may read the GT); tools do'
            for rel, line, importer, module, target in package_imports(root)
            if target == walled and importer != walled]


#: the units a weakly supervised training run executes
TRAINING = ('datasets/', 'label_generators/', 'matchers/', 'models/',
            'engine/', 'self_training/')
#: the units that build or read the 3D GT (or rebuild it to measure)
GT_PRODUCERS = ('data_preparation/', 'analysis/')


def training_imports(root, training=TRAINING, producers=GT_PRODUCERS):
    """One message per import of a GT producer by a training unit, in the
    package folder ``root`` of :data:`PACKAGE`."""
    return [f'projects/maprf/{rel}:{line} imports {module}: a training path '
            f'({importer}) imports no GT producer ({target})'
            for rel, line, importer, module, target in package_imports(root)
            if importer in training and target in producers]


def test_no_training_path_imports_a_gt_producer():
    """The GT firewall as an import rule: datasets, label generators,
    matchers, models, engine and self-training import neither the data
    preparation (the synthetic world, the converters, the map readers)
    nor the analysis package, lazily or not."""
    for unit in TRAINING + GT_PRODUCERS:
        assert (PACKAGE_ROOT / unit / '__init__.py').is_file(), unit
    problems = training_imports(PACKAGE_ROOT)
    assert not problems, '\n'.join(problems)


def test_the_gt_rule_catches_a_training_module_that_imports_the_gt(
        tmp_path):
    """On a copy of the package in which one label generator imports the
    synthetic world's builder inside a function, the rule names it."""
    import shutil
    root = tmp_path / 'projects' / 'maprf'
    shutil.copytree(PACKAGE_ROOT, root,
                    ignore=shutil.ignore_patterns('__pycache__'))
    assert training_imports(root) == []
    target = root / 'label_generators' / 'ipm_labeler.py'
    target.write_text(target.read_text() + (
        '\n\ndef _peek():\n'
        '    from ..data_preparation.synthetic.scene import build_scene\n'
        '    return build_scene\n'))
    problems = training_imports(root)
    assert len(problems) == 1 and problems[0].startswith(
        'projects/maprf/label_generators/ipm_labeler.py:'), problems
    assert 'projects.maprf.data_preparation.synthetic.scene' in problems[0]


#: the evaluators' reader of the 3D GT (``evaluation/gt_reader.py``) and
#: what calls it (``evaluation/label_quality.py``)
GT_READERS = ('load_gt', 'gt_reader', 'label_quality')
#: the one training module that may import a GT reader: the hook scores
#: a round's label set for the report after the round, where the config
#: opts in (``analysis_gt_file``)
READER_ALLOWED = {'self_training/self_training_hook.py': {'label_quality'}}


def gt_reader_imports(root, training=TRAINING, readers=GT_READERS,
                      allowed=READER_ALLOWED):
    """One message per import of a GT reader by name (``from ... import
    load_gt``, or its module) in a training unit of the package folder
    ``root``, but the ``allowed`` ones."""
    found = []
    for unit in training:
        for path in sorted((root / unit).rglob('*.py')):
            exempt = allowed.get(path.relative_to(root).as_posix(), set())
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                names = ([a.name for a in node.names] if isinstance(
                    node, ast.ImportFrom) else [])
                names += ([node.module or ''] if isinstance(
                    node, ast.ImportFrom) else [])
                names += ([a.name for a in node.names] if isinstance(
                    node, ast.Import) else [])
                hits = [n for n in names
                        if n.rsplit('.', 1)[-1] in readers
                        and n.rsplit('.', 1)[-1] not in exempt]
                found += [f'projects/maprf/{path.relative_to(root)}:'
                          f'{node.lineno} imports {hit}: a training path '
                          f'({unit}) does not read the GT' for hit in hits]
    return found


def test_no_training_path_imports_the_gt_reader(tmp_path):
    """Only evaluators and analysis read the GT (``load_gt``); the rule
    names a training module made to import it."""
    import shutil
    assert not gt_reader_imports(PACKAGE_ROOT), '\n'.join(
        gt_reader_imports(PACKAGE_ROOT))
    root = tmp_path / 'maprf'
    shutil.copytree(PACKAGE_ROOT, root,
                    ignore=shutil.ignore_patterns('__pycache__'))
    target = root / 'matchers' / 'hierarchical_matcher.py'
    target.write_text(target.read_text()
                      + '\n\nfrom ..evaluation import load_gt  # noqa\n')
    target = root / 'self_training' / 'self_training_round.py'
    target.write_text(target.read_text() + (
        '\n\ndef _peek():\n'
        '    from ..evaluation import label_quality\n'
        '    return label_quality\n'))
    problems = gt_reader_imports(root)
    assert len(problems) == 2, problems
    assert problems[0].startswith(
        'projects/maprf/matchers/hierarchical_matcher.py:'), problems
    assert problems[1].startswith(
        'projects/maprf/self_training/self_training_round.py:'), problems


def test_the_package_keeps_the_doc_floors():
    """Every unit of the package is on one floor of the doc, and no
    module imports its own floor or one above."""
    floors = doc_floors(DOC.read_text())
    problems = floor_problems(PACKAGE_ROOT, floors)
    assert not problems, '\n'.join(problems)
    problems = upward_imports(PACKAGE_ROOT, floors)
    assert not problems, '\n'.join(problems)


def test_nothing_of_the_package_imports_analysis():
    """``analysis/`` may read or rebuild the 3D GT: no module outside it,
    the package's ``__init__.py`` included, imports it, so that no
    training path can load it (the GT firewall as an import rule)."""
    assert (PACKAGE_ROOT / 'analysis' / '__init__.py').is_file()
    problems = imports_of(PACKAGE_ROOT, 'analysis/')
    assert not problems, '\n'.join(problems)


def test_checker_catches_upward_and_sideways_imports_only(tmp_path):
    """On a made-up package, the checker reports a lazy upward import, a
    sideways one and one of the top package, but neither a downward import
    nor one within a subpackage; and it names a unit on no floor."""
    root = tmp_path / 'projects' / 'maprf'
    files = {
        '__init__.py': 'from . import high, low, side\n',
        'low.py': 'def lazy():\n    from .high import deep\n',
        'high/__init__.py': 'from .deep import x\n',
        'high/deep/__init__.py': 'from ...low import lazy\nx = 1\n',
        'high/deep/more.py': 'from .. import deep\nimport projects.maprf\n',
        'side/__init__.py': 'from projects.maprf.high.deep import x\n',
    }
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    text = ('### Who imports whom\n\n1. `low.py`: nothing.\n2. Side by '
            'side:\n   - `high/`: low\n   - `side/`: low\n3. '
            '`projects/maprf/__init__.py` imports every floor.\n\n#')
    floors = doc_floors(text)
    assert floors == {'low.py': 1, 'high/': 2, 'side/': 2, '__init__.py': 3}
    assert upward_imports(root, floors) == [
        'projects/maprf/high/deep/more.py:2 imports projects.maprf: '
        '__init__.py is on floor 3, high/ on floor 2; a floor imports only '
        'floors below it',
        'projects/maprf/low.py:2 imports projects.maprf.high: high/ is on '
        'floor 2, low.py on floor 1; a floor imports only floors below it',
        'projects/maprf/side/__init__.py:1 imports projects.maprf.high.deep: '
        'high/ is on floor 2, side/ on floor 2; a floor imports only floors '
        'below it',
    ]
    (root / 'high' / 'uses.py').write_text('from ..side import x\n')
    (root / 'side' / 'own.py').write_text('from . import x\n')
    assert imports_of(root, 'side/') == [
        'projects/maprf/__init__.py:1 imports projects.maprf.side: nothing '
        'of the package imports side/ (it may read the GT); tools do',
        'projects/maprf/high/uses.py:1 imports projects.maprf.side: nothing '
        'of the package imports side/ (it may read the GT); tools do']
    (root / 'new').mkdir()
    (root / 'new' / '__init__.py').write_text('')
    del floors['low.py']
    assert floor_problems(root, floors) == [
        'projects/maprf/low.py is on no floor: add it to the list "Who '
        'imports whom" of docs/architecture.md, section 1',
        'projects/maprf/new/ is on no floor: add it to the list "Who '
        'imports whom" of docs/architecture.md, section 1']
