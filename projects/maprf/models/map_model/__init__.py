"""The MapQR-style map model and its parts (being built: the backbone, the
neck, the assigner, its matching costs, the losses and the decoding
first)."""
from .decoding import decode_topk
from .fpn import FPN
from .losses import direction_cosine_loss, points_l1_loss, sigmoid_focal_loss
from .map_hungarian_assigner import MapAssignResult, MapHungarianAssigner
from .matching_costs import (focal_cost, normalize_points,
                             ordered_points_l1_cost)
from .resnet import ResNet

__all__ = [
    'FPN', 'MapAssignResult', 'MapHungarianAssigner', 'ResNet', 'decode_topk',
    'direction_cosine_loss', 'focal_cost', 'normalize_points',
    'ordered_points_l1_cost', 'points_l1_loss', 'sigmoid_focal_loss'
]
