"""Matchers: which of a frame's predictions condition the MC-NeRF
(Map-to-Ray Matching and the paper's two alternatives), their shared
costs and the ray groups."""
from .assignment import focal_class_cost, gated_matches, hungarian
from .base_matcher import BaseMatcher
from .confidence_nms_matcher import ConfidenceNMSMatcher
from .cross_view_cost import cross_view_costs, mutual_costs
from .hierarchical_matcher import HierarchicalMatcher
from .map_to_ray_cost import map_to_ray_cost
from .map_to_ray_matcher import MapToRayMatcher
from .ray_groups import (RayGroups, paired_point_ray_distances,
                         point_ray_distances)

__all__ = [
    'BaseMatcher', 'ConfidenceNMSMatcher', 'HierarchicalMatcher',
    'MapToRayMatcher', 'RayGroups', 'cross_view_costs', 'focal_class_cost',
    'gated_matches', 'hungarian', 'map_to_ray_cost', 'mutual_costs',
    'paired_point_ray_distances', 'point_ray_distances'
]
