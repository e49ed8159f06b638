"""LabelSetWriter: writing a label set scene by scene, atomically, with
provenance, resumably; for any producer (``tools/make_labels.py``, the
first-use preparation of a config's label set, the self-training hook)."""
import json
import os
import os.path as osp
import shutil
import tempfile
import time
from dataclasses import asdict
from typing import Dict, Optional, Sequence
from urllib.parse import quote, unquote

from ..structures import (MapElements, MapJSONSample, data_identity,
                          dump_map_json, is_gt_path, load_map_json,
                          provenance_mismatches)
from ..utils import (ThreadGovernor, dump_json_atomic, governed, read_json,
                     share_items, wait_until)

__all__ = ['LabelSetWriter', 'label_set_provenance', 'write_label_set']


def label_set_provenance(generator, dataset, split: str, **extra) -> dict:
    """The provenance of a generator's label set for a dataset split:
    ``label_set`` (the generator's name), ``generator`` (its settings),
    ``data_root`` (absolute), ``split``, ``source`` (the data root's
    identity, :func:`data_identity`), ``labels2d_noise`` (the dataset's
    2D-label noise, where it has any) and the keyword arguments ``extra``,
    JSON-ready (e.g. ``round``, the map checkpoint, the matcher).

    Args:
        generator: a label generator (``label_set``, ``settings()``).
        dataset: its frames (``data_root``; ``data_meta`` if it has one).
        split (str): the split's name.
    """
    provenance = dict(
        label_set=generator.label_set, generator=generator.settings(),
        data_root=osp.abspath(dataset.data_root), split=split,
        source=data_identity(getattr(dataset, 'data_meta', {})), **extra)
    noise = getattr(dataset, 'labels2d_noise', None)
    if noise:  # labels made from noisy 2D labels say so
        provenance['labels2d_noise'] = asdict(noise)
    return provenance


_SUFFIX = '.scene.json'


def _scene_file(scene: str) -> str:
    """An injective, path-safe file name for a scene's labels (percent
    encoding, dots included, so no name is hidden or reaches out of the
    folder; :func:`_scene_of` reads the name back)."""
    return quote(scene, safe='-_').replace('.', '%2E') + _SUFFIX


def _scene_of(file_name: str) -> str:
    return unquote(file_name[:-len(_SUFFIX)])


class LabelSetWriter:
    """Writes a label set (map JSON, no scores) scene by scene.

    Each finished scene is kept in ``OUT.partial/`` (one file per scene,
    written atomically) until :meth:`finish` writes ``OUT`` atomically and
    removes the folder, so an interrupted producer resumes where it
    stopped. The folder records the provenance; a folder holding a run
    with other provenance is refused. Several processes may add scenes to
    one writer's folder at once (each scene by one of them).

    Args:
        out (str): the label set to write.
        provenance (dict): JSON-ready, recorded in ``meta`` (see
            :func:`label_set_provenance`).

    Raises:
        ValueError: ``out`` lies in a data root's ``gt/`` folder (a label
            set never replaces the GT), or the folder holds an unfinished
            run with other provenance.
    """

    def __init__(self, out: str, provenance: dict):
        if is_gt_path(out):
            raise ValueError(f'{out}: a label set is not written into a '
                             "gt/ folder (the evaluators' GT); choose "
                             'another path, e.g. <data root>/labels/')
        self.out = out
        self.partial = out + '.partial'
        self.provenance = json.loads(json.dumps(provenance))  # as stored
        self._open()

    def _open(self):
        settings = osp.join(self.partial, 'run.json')
        if not osp.isfile(settings):
            # made whole in a temporary folder, then renamed into place: a
            # crash leaves either no folder or one with its settings
            parent = osp.dirname(osp.abspath(self.out))
            os.makedirs(parent, exist_ok=True)
            fresh = tempfile.mkdtemp(dir=parent, prefix='.partial.')
            dump_json_atomic(self.provenance, osp.join(fresh, 'run.json'))
            try:
                os.rename(fresh, self.partial)
            except OSError:  # another process made it first, or a crash
                shutil.rmtree(fresh, ignore_errors=True)  # left it empty
                if not osp.isfile(settings):
                    os.rmdir(self.partial)
                    return self._open()
        earlier = read_json(settings, 'the settings of an unfinished run')
        if earlier != self.provenance:
            differ = sorted(k for k in set(earlier) | set(self.provenance)
                            if earlier.get(k) != self.provenance.get(k))
            raise ValueError(
                f'{self.partial} holds an unfinished run with other '
                f'settings (they differ in {differ}: {earlier}); delete it '
                'to start over')

    @property
    def done(self) -> set:
        """The scenes finished so far (by any process)."""
        return {_scene_of(name) for name in os.listdir(self.partial)
                if name.endswith(_SUFFIX)}

    def add(self, scene: str, labels: Dict[str, MapElements]) -> None:
        """Keeps a finished scene's labels (atomically).

        Args:
            scene (str): the scene's name.
            labels (dict): token -> MapElements of the scene's frames.
        """
        dump_map_json(osp.join(self.partial, _scene_file(scene)),
                      (MapJSONSample.from_elements(t, e)
                       for t, e in labels.items()),
                      meta=dict(scene=scene), with_scores=False)

    def finish(self, tokens: Sequence[str], **meta) -> dict:
        """Writes the label set of the kept scenes, entries in ``tokens``'
        order (tokens without labels get no entry), and removes the
        folder; keyword arguments ``meta`` become further ``meta`` entries
        (e.g. ``seconds``).

        Args:
            tokens (Sequence[str]): the split's frames, in order.

        Returns:
            dict: ``frames`` (with an entry) and ``elements``.
        """
        samples = {}
        for name in sorted(os.listdir(self.partial)):
            if name.endswith(_SUFFIX):
                samples.update(load_map_json(osp.join(self.partial,
                                                      name)).samples)
        ordered = [samples[t] for t in tokens if t in samples]
        dump_map_json(self.out, ordered,
                      meta=dict(self.provenance, frames=len(ordered), **meta),
                      with_scores=False)
        shutil.rmtree(self.partial)
        return dict(frames=len(ordered),
                    elements=sum(len(s) for s in ordered))


def _written(out: str, provenance: dict) -> bool:
    """Whether ``out`` is a finished label set with this provenance."""
    return (osp.isfile(out) and
            not provenance_mismatches(load_map_json(out).meta, provenance))


def _stats_since(stats: dict, before: dict) -> dict:
    """A generator's counts (``stats``) less those it had before."""
    return {k: v - before.get(k, 0) for k, v in stats.items()}


def write_label_set(generator, dataset, out: str, split: str,
                    progress: bool = True, rank: int = 0,
                    world_size: int = 1, extra: Optional[dict] = None,
                    poll_seconds: float = 2.0,
                    governor: Optional[ThreadGovernor] = None,
                    workers: int = 1) -> dict:
    """Labels every frame of a dataset split with a generator and writes
    the label set (see :class:`LabelSetWriter`; resumable, atomic).

    With ``world_size > 1`` (processes of one run that share the file
    system, before or without a process group) each rank labels its share
    of the scenes; rank 0 then waits for the others' scenes and writes the
    file, and the other ranks wait for the file. Nobody waits at a barrier.
    A single process (``world_size`` 1) with ``workers > 1`` shares the
    unfinished scenes with forked workers (:func:`share_items`; at most one
    a scene) and adds their counts to the generator's ``stats`` (float
    sums then differ from one process's in their last bits).

    Args:
        generator (BaseLabelGenerator): the generator.
        dataset: the frames (with 2D labels; see :class:`SceneFrames`).
        out (str): the label set to write.
        split (str): the split's name, for provenance.
        progress (bool): show a progress bar (of this process's share).
        rank (int): this process's rank.
        world_size (int): the number of processes.
        extra (dict, optional): further provenance (e.g. ``round``).
        poll_seconds (float): how often waiting ranks look, seconds.
        governor (ThreadGovernor, optional): stepped before each scene
            (without workers).
        workers (int): processes of a single process's labelling
            (:func:`scene_workers`); ignored where ``world_size > 1``.

    Returns:
        dict: ``frames``, ``elements``, ``fresh`` (frames labelled by this
        process and its workers), ``resumed_scenes`` (finished before this
        run) and ``seconds`` (this process's labelling, wall clock).

    Raises:
        ValueError: an unfinished run with other settings, or bad input
            (naming the scene).
    """
    provenance = label_set_provenance(generator, dataset, split,
                                      **(extra or {}))
    if rank != 0 and _written(out, provenance):  # rank 0 was quicker
        return dict(frames=len(load_map_json(out).samples), elements=None,
                    fresh=0, resumed_scenes=0, seconds=0.0)
    writer = LabelSetWriter(out, provenance)
    done = writer.done
    scenes = list(dict.fromkeys(info['scene'] for info in dataset.data_list))
    before = dict(getattr(generator, 'stats', {}))

    def label(mine: list, show: bool, governed_by, forked: bool) -> tuple:
        """Labels the scenes ``mine``: their frames, and a forked
        worker's counts."""
        fresh = 0
        for scene, labels in governed(generator.label_scenes(
                dataset, skip=done, only=mine, progress=show), governed_by):
            writer.add(scene, labels)
            fresh += len(labels)
        return fresh, (_stats_since(generator.stats, before)
                       if forked and hasattr(generator, 'stats') else {})

    start = time.perf_counter()
    if world_size > 1:  # by index among all, as every rank deals them
        fresh = label([s for i, s in enumerate(scenes)
                       if i % world_size == rank and s not in done],
                      progress, governor, False)[0]
    else:  # the unfinished scenes, among at most as many processes
        todo = [s for s in scenes if s not in done]
        alone = min(workers, len(todo)) <= 1
        results = share_items(lambda mine, k: label(
            mine, progress and k == 0, governor if alone else None, k > 0),
            todo, workers)
        fresh = sum(r[0] for r in results)
        for _, counts in results[1:]:  # the forked workers' counts
            for key, value in counts.items():
                generator.stats[key] = generator.stats.get(key, 0) + value
    seconds = time.perf_counter() - start
    if rank != 0:
        wait_until(lambda: _written(out, writer.provenance),
                   f'the label set {out}', poll_seconds)
        return dict(frames=len(load_map_json(out).samples), elements=None,
                    fresh=fresh, resumed_scenes=len(done), seconds=seconds)
    wait_until(lambda: writer.done >= set(scenes),
               f'the other ranks\' scenes of {out}', poll_seconds)
    stats = writer.finish([info['token'] for info in dataset.data_list],
                          seconds=round(seconds, 1))
    return dict(stats, fresh=fresh, resumed_scenes=len(done),
                seconds=seconds)
