"""What a finished self-training round left in its stage folder, read
back: the trained MC-NeRF, the frames' predictions and matches (for
pictures and analysis)."""
import copy

from ..registry import MODELS
from ..structures import load_predictions
from .stages import StageFolder, load_matches, load_nerf

__all__ = ['load_round']


def load_round(folder: str, device: str = 'cpu'):
    """The trained MC-NeRF of a round's stage folder, with the frames'
    predictions and matches.

    Args:
        folder (str): the round's folder (``LABELS.json.round``) after its
            ``nerf`` stage.
        device (str): where the field goes.

    Returns:
        tuple: ``nerf`` (MCNeRF, eval mode), ``predictions`` and
        ``matches`` (token -> MapPrediction / InstanceMatches).

    Raises:
        FileNotFoundError: the folder has no trained field.
    """
    stages = StageFolder(folder)
    nerf = MODELS.build(copy.deepcopy(stages.settings('nerf')['nerf']))
    load_nerf(nerf.to(device), stages.path('nerf.pth'))
    return (nerf, load_predictions(stages.path('predictions.json')),
            load_matches(stages.path('matches.json')))
