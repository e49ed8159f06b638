"""PredictionLabeler: the map model's own kept predictions as the next
round's labels (self-training without the MC-NeRF; the paper's Table III,
"w/o NeRF")."""
from typing import Dict, Optional

from ..datasets.scene_frames import SceneFrames
from ..registry import LABEL_GENERATORS
from ..structures import InstanceMatches, MapElements, MapPrediction
from .base_label_generator import BaseLabelGenerator

__all__ = ['PredictionLabeler']


@LABEL_GENERATORS.register_module()
class PredictionLabeler(BaseLabelGenerator):
    """Labels each frame with the predictions its matcher kept, as they
    are (points unchanged, scores dropped). Reads no 3D map and no field.

    Args:
        predictions (dict): token -> the frame's MapPrediction.
        matches (dict): token -> the frame's InstanceMatches.
        provenance (dict, optional): JSON-ready provenance of the
            predictions and matches, recorded in :meth:`settings`.
    """

    label_set = 'predictions'

    def __init__(self,
                 predictions: Optional[Dict[str, MapPrediction]] = None,
                 matches: Optional[Dict[str, InstanceMatches]] = None,
                 provenance: Optional[dict] = None):
        self.predictions = predictions or {}
        self.matches = matches or {}
        self.provenance = dict(provenance or {})
        #: counts over the frames labelled so far
        self.stats = dict(frames=0, kept=0)

    def description(self) -> str:
        return 'prediction labels'

    def settings(self) -> dict:
        return dict(generator='PredictionLabeler', **self.provenance)

    def label_scene(self, scene: SceneFrames) -> Dict[str, MapElements]:
        """The kept predictions of every frame of a scene.

        Returns:
            dict: token -> MapElements ((N, P, 3), ego frame, metres, no
            scores).

        Raises:
            ValueError: a frame without predictions or matches.
        """
        out = {}
        for token in scene.tokens:
            if token not in self.predictions or token not in self.matches:
                raise ValueError(f'{token}: no predictions or matches for '
                                 'this frame')
            kept = self.matches[token].select(self.predictions[token])
            out[token] = MapElements(kept.elements.labels,
                                     kept.elements.points)
            self.stats['frames'] += 1
            self.stats['kept'] += len(kept.elements)
        return out
