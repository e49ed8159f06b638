"""The MapQR-style map model and its parts: backbone, neck, BEV encoder
with height-kernel attention, scatter-and-gather decoder, per-layer heads,
assigner, losses, auxiliary segmentation heads, decoding."""
from .bev_former_encoder import BEVFormerEncoder
from .bev_seg_head import BEVSegHead
from .decoding import decode_topk
from .deformable_attention import DeformableAttention, deformable_sample
from .fpn import FPN
from .height_kernel_attention import HeightKernelAttention
from .instance_point_attention import InstancePointAttention
from .instance_point_decoder import InstancePointDecoder, inverse_sigmoid
from .losses import direction_cosine_loss, points_l1_loss, sigmoid_focal_loss
from .map_data_preprocessor import MapDataPreprocessor
from .map_head import MapHead, MapHeadOutputs
from .map_hungarian_assigner import MapAssignResult, MapHungarianAssigner
from .map_qr import MapQR
from .matching_costs import (focal_cost, normalize_points,
                             ordered_points_l1_cost)
from .positional_encoding import sine_embedding
from .pv_seg_head import PVSegHead
from .resnet import ResNet
from .seg_losses import class_masks, segmentation_bce

__all__ = [
    'BEVFormerEncoder', 'BEVSegHead', 'DeformableAttention', 'FPN',
    'HeightKernelAttention', 'InstancePointAttention', 'InstancePointDecoder',
    'MapAssignResult', 'MapDataPreprocessor', 'MapHead', 'MapHeadOutputs',
    'MapHungarianAssigner', 'MapQR', 'PVSegHead', 'ResNet', 'class_masks',
    'decode_topk', 'deformable_sample', 'direction_cosine_loss',
    'focal_cost', 'inverse_sigmoid', 'normalize_points',
    'ordered_points_l1_cost', 'points_l1_loss', 'segmentation_bce',
    'sigmoid_focal_loss', 'sine_embedding'
]
