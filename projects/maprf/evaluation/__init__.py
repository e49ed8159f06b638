"""Evaluation: the Chamfer-AP protocol (functional/) and its mmengine
metric (metrics/)."""
from .functional import (ChamferAPResult, ElementDistances, chamfer_ap,
                         element_distances)
from .metrics import ChamferAPMetric
from .report import format_ap_table, format_distance_table

__all__ = ['ChamferAPResult', 'ElementDistances', 'chamfer_ap',
           'element_distances', 'ChamferAPMetric', 'format_ap_table',
           'format_distance_table']
