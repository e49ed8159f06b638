"""A self-training round's sample picture: one training frame's new label
set (solid, BEV) against the predictions that conditioned it (dashed, BEV
and projected into every camera's 2D labels)."""
import copy
from typing import Optional

from ..registry import DATASETS
from ..structures import MapJSONSample, load_map_json, load_predictions
from ..visualization import draw_frame

__all__ = ['draw_round_sample']


def draw_round_sample(cfg, label_file: str, out_file: str,
                      predictions_file: Optional[str] = None,
                      token: Optional[str] = None) -> str:
    """Writes the PNG of one training frame.

    Args:
        cfg (Config): the run's config (its training dataset).
        label_file (str): the round's label set.
        out_file (str): the PNG (written atomically).
        predictions_file (str, optional): the predictions file of the
            round's stage folder.
        token (str, optional): the frame (default: the split's middle one).

    Returns:
        str: the frame's token.
    """
    dataset = DATASETS.build(dict(
        copy.deepcopy(cfg.train_dataloader.dataset), label_file=None,
        label_expect=None, pipeline=[], load_images=True,
        load_labels2d=True, test_mode=False))
    token = token or dataset.data_list[len(dataset) // 2]['token']
    labels = load_map_json(label_file).samples.get(token)
    prediction = None
    if predictions_file:
        prediction = MapJSONSample.from_elements(
            token, load_predictions(predictions_file)[token].elements)
    draw_frame(dataset[dataset.index_of(token)], labels, out_file,
               prediction, reference_name='labels')
    return token
