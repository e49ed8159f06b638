"""StageFolder: where a self-training round keeps each stage's output, so
that a round started again reuses what an identical earlier run made.

A stage's output files are written atomically first, then its record
``<stage>.stage.json`` (its settings, the files and a report); a stage is
done when its record exists with the same settings and its files are
there. Changing a stage's settings makes it (and, through their settings,
the stages after it) run again.
"""
import json
import os
import os.path as osp
from typing import Optional, Sequence

from ...utils import dump_json_atomic, read_json

__all__ = ['StageFolder']


class StageFolder:
    """A round's stage outputs in one folder.

    Args:
        root (str): the folder (e.g. ``LABELS.json.round``).
    """

    def __init__(self, root: str):
        self.root = root
        os.makedirs(root, exist_ok=True)

    def path(self, name: str) -> str:
        """The path of a file in the folder."""
        return osp.join(self.root, name)

    def _record(self, stage: str) -> str:
        return self.path(f'{stage}.stage.json')

    def done(self, stage: str, settings: dict) -> Optional[dict]:
        """The report of a finished stage with these settings, or None
        (not run, other settings, or a file missing).

        Args:
            stage (str): the stage's name.
            settings (dict): JSON-ready settings the stage ran with.
        """
        record = self._record(stage)
        if not osp.isfile(record):
            return None
        earlier = read_json(record, f'the record of stage {stage!r}')
        if earlier.get('settings') != json.loads(json.dumps(settings)):
            return None
        if not all(osp.isfile(self.path(f)) for f in earlier['files']):
            return None
        return earlier['report']

    def settings(self, stage: str) -> dict:
        """The settings a finished stage recorded.

        Raises:
            FileNotFoundError: the stage has not finished here.
        """
        return read_json(self._record(stage),
                         f'the record of stage {stage!r}')['settings']

    def finish(self, stage: str, settings: dict, files: Sequence[str],
               report: dict) -> dict:
        """Records a stage whose files (names in the folder) are written.

        Args:
            stage (str): the stage's name.
            settings (dict): JSON-ready settings it ran with.
            files (Sequence[str]): its output files.
            report (dict): JSON-ready figures (times, counts).

        Returns:
            dict: ``report``.
        """
        dump_json_atomic(dict(settings=settings, files=list(files),
                              report=report), self._record(stage),
                         indent=1)
        return report
