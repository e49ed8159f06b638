"""A label set's quality: its Chamfer AP against the GT, as the
self-training report records it (an evaluator: it reads the GT through
:func:`load_gt`)."""
from ..structures import load_map_json
from .functional import chamfer_ap
from .gt_reader import load_gt

__all__ = ['label_quality']


def label_quality(label_file: str, gt_file: str) -> dict:
    """A label set's Chamfer AP against a GT file (BEV and 3D).

    Args:
        label_file (str): the label set (map JSON).
        gt_file (str): the training split's GT (map JSON).

    Returns:
        dict: ``{space: {'mAP': x, 'AP': {class: x}}}`` for ``bev`` and
        ``3d`` (the self-training report's shape).
    """
    labels, gt = load_map_json(label_file), load_gt(gt_file)
    scores = {}
    for space, dims in (('bev', 2), ('3d', 3)):
        result = chamfer_ap(labels.samples, gt.samples, gt.classes, dims)
        scores[space] = dict(mAP=result.mAP, AP=dict(result.class_AP))
    return scores
