"""ChamferAPMetric: the Chamfer-AP protocol as an mmengine metric."""
from typing import Optional, Sequence, Union

from mmengine.evaluator import BaseMetric
from mmengine.logging import MMLogger

from ...registry import METRICS
from ...structures import (MAP_CLASSES, MapJSONSample, MapPrediction,
                           dump_map_json)
from ..functional import chamfer_ap
from ..gt_reader import load_gt
from ..report import format_ap_table

__all__ = ['ChamferAPMetric']

_SPACE = {2: 'bev', 3: '3d'}


@METRICS.register_module()
class ChamferAPMetric(BaseMetric):
    """Chamfer-distance AP of predicted map elements against a GT file.

    The GT is read from ``gt_file`` (map JSON), never from the samples, so a
    weakly supervised training split carries no 3D map. ``process`` takes the
    model's :class:`~projects.maprf.structures.MapPrediction` outputs.

    Reported keys (with the metric's prefix, default ``chamfer``):
    ``bev/mAP``, ``bev/<class>_AP`` and the same under ``3d/``; the log also
    gets the settings and a table with the AP at each threshold.

    Args:
        gt_file (str): the split's GT file (map JSON).
        dims (int | Sequence[int]): 2 (BEV), 3 (3D), or both. Defaults to
            (2, 3).
        thresholds (Sequence[float]): Chamfer thresholds, metres. Defaults
            to (0.5, 1.0, 1.5).
        classes (Sequence[str]): class names by label id.
        num_sample (int): resampling points. Defaults to 100.
        buffer_width (float): pre-filter buffer half-width, metres. Defaults
            to 2.0.
        prediction_file (str, optional): also write the predictions there
            (map JSON, atomically).
        collect_device (str): 'cpu' or 'gpu' for gathering across ranks.
        prefix (str, optional): key prefix. Defaults to 'chamfer'.
    """

    default_prefix = 'chamfer'

    def __init__(self,
                 gt_file: str,
                 dims: Union[int, Sequence[int]] = (2, 3),
                 thresholds: Sequence[float] = (0.5, 1.0, 1.5),
                 classes: Sequence[str] = MAP_CLASSES,
                 num_sample: int = 100,
                 buffer_width: float = 2.0,
                 prediction_file: Optional[str] = None,
                 collect_device: str = 'cpu',
                 prefix: Optional[str] = None):
        super().__init__(collect_device=collect_device, prefix=prefix)
        self.gt_file = gt_file
        self.dims = (dims, ) if isinstance(dims, int) else tuple(dims)
        if not set(self.dims) <= {2, 3}:
            raise ValueError(f'dims must be 2 and/or 3, got {dims}')
        self.thresholds = tuple(float(t) for t in thresholds)
        self.classes = tuple(classes)
        self.num_sample = num_sample
        self.buffer_width = buffer_width
        self.prediction_file = prediction_file

    def process(self, data_batch, data_samples: Sequence[MapPrediction]):
        """Keeps each frame's predictions (numpy, on CPU)."""
        for prediction in data_samples:
            if not isinstance(prediction, MapPrediction):
                raise TypeError('ChamferAPMetric expects MapPrediction '
                                f'outputs, got {type(prediction).__name__}')
            self.results.append(
                MapJSONSample.from_elements(prediction.token,
                                            prediction.elements))

    def compute_metrics(self, results: list) -> dict:
        """Evaluates the gathered predictions against ``gt_file``."""
        logger = MMLogger.get_current_instance()
        predictions = {sample.token: sample for sample in results}
        if self.prediction_file:
            dump_map_json(
                self.prediction_file,
                predictions.values(),
                meta=dict(source='ChamferAPMetric predictions'),
                classes=self.classes)
            logger.info(f'Predictions written to {self.prediction_file}')
        gt = load_gt(self.gt_file, self.classes)
        metrics = {}
        for dims in self.dims:
            result = chamfer_ap(predictions, gt.samples, self.classes, dims,
                                self.thresholds, self.num_sample,
                                self.buffer_width)
            settings = ', '.join(f'{k}={v}' for k, v in result.settings.items()
                                 if k != 'classes')
            logger.info(f'Chamfer AP on {self.gt_file} '
                        f'({len(predictions)} predicted frames): {settings}')
            logger.info('\n' + format_ap_table(
                result, f'Chamfer AP ({_SPACE[dims].upper()})'))
            space = _SPACE[dims]
            metrics[f'{space}/mAP'] = result.mAP
            for name in self.classes:
                metrics[f'{space}/{name}_AP'] = result.class_AP[name]
        return metrics
