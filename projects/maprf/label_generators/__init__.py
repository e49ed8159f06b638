"""Label generators: weak 3D labels from 2D labels (IPM) and, later,
pseudo labels from the MC-NeRF; the shared polyline fitting; writing
label sets."""
from .ipm_labeler import GroundModel, IPMLabeler, labelled_rays
from .label_set_writer import write_label_set
from .polyline_fitting import (fit_instances, fit_rectangle, order_open,
                               voxel_centres)

__all__ = ['GroundModel', 'IPMLabeler', 'fit_instances', 'fit_rectangle',
           'labelled_rays', 'order_open', 'voxel_centres', 'write_label_set']
