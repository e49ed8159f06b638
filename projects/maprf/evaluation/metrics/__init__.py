from .chamfer_ap_metric import ChamferAPMetric

__all__ = ['ChamferAPMetric']
