"""Evaluation: the Chamfer-AP protocol (functional/), its mmengine metric
(metrics/) and the evaluators' GT reader."""
from .functional import (ChamferAPResult, ElementDistances, chamfer_ap,
                         element_distances)
from .gt_reader import load_gt
from .label_quality import label_quality
from .metrics import ChamferAPMetric
from .report import format_ap_table, format_distance_table

__all__ = ['ChamferAPResult', 'ElementDistances', 'chamfer_ap',
           'element_distances', 'ChamferAPMetric', 'format_ap_table',
           'format_distance_table', 'label_quality', 'load_gt']
