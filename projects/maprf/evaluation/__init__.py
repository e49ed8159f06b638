"""Evaluation: the Chamfer-AP protocol (functional/) and its mmengine
metric (metrics/)."""
from .functional import ChamferAPResult, chamfer_ap
from .metrics import ChamferAPMetric
from .report import format_ap_table

__all__ = ['ChamferAPResult', 'chamfer_ap', 'ChamferAPMetric',
           'format_ap_table']
