"""The MapQR-style map model and its parts (being built: the assigner, its
matching costs and the losses first)."""
from .losses import direction_cosine_loss, points_l1_loss, sigmoid_focal_loss
from .map_hungarian_assigner import MapAssignResult, MapHungarianAssigner
from .matching_costs import (focal_cost, normalize_points,
                             ordered_points_l1_cost)

__all__ = ['MapAssignResult', 'MapHungarianAssigner', 'direction_cosine_loss',
           'focal_cost', 'normalize_points', 'ordered_points_l1_cost',
           'points_l1_loss', 'sigmoid_focal_loss']
