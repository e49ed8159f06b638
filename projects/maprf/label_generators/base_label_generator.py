"""BaseLabelGenerator: what every producer of label sets (IPM weak labels,
NeRF pseudo labels) has in common."""
from abc import ABCMeta, abstractmethod
from typing import Dict, Iterator, Optional, Sequence, Tuple

from tqdm import tqdm

from ..datasets.scene_frames import SceneFrames, dataset_scenes
from ..structures import GTAccessError, MapElements
from ..utils import weak_supervision

__all__ = ['BaseLabelGenerator']


class BaseLabelGenerator(metaclass=ABCMeta):
    """Makes map elements for every frame of a dataset split, scene by
    scene, from what a weakly supervised run may read (2D labels,
    calibration, poses; a map model's predictions), never a 3D map.

    Subclasses set :attr:`label_set` and implement :meth:`settings` and
    :meth:`label_scene`; :class:`LabelSetWriter` writes what
    :meth:`label_scenes` yields. :meth:`label_scene` runs in the
    weak-supervision scope: a GT read there raises
    :class:`GTAccessError`.
    """

    #: the label sets' name in their provenance (``meta.label_set``)
    label_set: str = ''
    #: whether a self-training round trains an MC-NeRF for it (its
    #: ``nerf`` argument)
    needs_nerf: bool = False
    #: whether a self-training round gives it the previous round's label
    #: set (its ``previous`` argument: token -> MapElements)
    needs_previous: bool = False

    def description(self) -> str:
        """A short name for progress bars and logs."""
        return self.label_set or type(self).__name__

    @abstractmethod
    def settings(self) -> dict:
        """The generator's settings, JSON-ready (recorded as provenance;
        a label set made with other settings is refused where a config
        asks for these)."""

    @abstractmethod
    def label_scene(self, scene: SceneFrames) -> Dict[str, MapElements]:
        """Labels of every frame of one scene.

        Args:
            scene (SceneFrames): the scene's frames and their neighbours.

        Returns:
            dict: token -> MapElements ((N, P, 3), ego frame, metres).
        """

    def label_scenes(self, dataset, skip: Sequence[str] = (),
                     only: Optional[Sequence[str]] = None,
                     progress: bool = True
                     ) -> Iterator[Tuple[str, Dict[str, MapElements]]]:
        """Labels scene by scene (only one scene is held at a time), for
        writers that keep finished scenes.

        Args:
            dataset: frames with 2D labels (see :class:`SceneFrames`);
                neighbours outside it are skipped.
            skip (Sequence[str]): scenes not to label (already done).
            only (Sequence[str], optional): label only these scenes (a
                rank's share).
            progress (bool): show a progress bar (frames).

        Yields:
            tuple: the scene's name and its frames' labels.

        Raises:
            ValueError: bad input, naming the scene and the cause.
        """
        scenes = list(dataset_scenes(dataset, skip, only))
        with tqdm(total=sum(map(len, scenes)), unit='frame',
                  desc=self.description(),
                  disable=not progress) as bar:
            for scene in scenes:
                try:
                    with weak_supervision(self.description()):
                        labels = self.label_scene(scene)
                except GTAccessError as e:  # keeps its type
                    raise GTAccessError(f'scene {scene.name}: {e}') from e
                except (ValueError, IndexError, KeyError) as e:
                    raise ValueError(f'scene {scene.name}: {e}') from e
                bar.update(len(scene))
                yield scene.name, labels

    def label_dataset(self, dataset,
                      progress: bool = True) -> Dict[str, MapElements]:
        """Labels of every frame of a dataset, in dataset order (see
        :meth:`label_scenes`).

        Returns:
            dict: token -> MapElements.
        """
        out = {}
        for _, labels in self.label_scenes(dataset, progress=progress):
            out.update(labels)
        return {info['token']: out[info['token']]
                for info in dataset.data_list}
