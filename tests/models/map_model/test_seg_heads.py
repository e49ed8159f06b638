"""Auxiliary segmentation heads: targets from the label elements and the
2D labels, losses that fall when they fit."""
import numpy as np
import torch

from projects.maprf.models.map_model import (BEVSegHead, PVSegHead,
                                             class_masks)
from projects.maprf.structures import MapElements

PC_RANGE = (-30.0, -15.0, -5.0, 30.0, 15.0, 3.0)


def test_class_masks_keep_thin_lines_when_pooled():
    semantic = torch.full((1, 8, 8), 255, dtype=torch.uint8)
    semantic[0, 3, :] = 1  # one-pixel line of class 1
    masks = class_masks(semantic, 3, (2, 2), merge=False, cell=(4, 4))
    assert masks.shape == (1, 3, 2, 2)
    assert masks[0, 1, 0].tolist() == [1.0, 1.0]
    assert masks[0, 1, 1].sum() == 0 and masks[0, [0, 2]].sum() == 0
    merged = class_masks(semantic, 3, (2, 2), merge=True, cell=(4, 4))
    assert merged.shape == (1, 1, 2, 2)


def test_pv_targets_do_not_depend_on_the_label_resolution():
    """Labels at the images' size and at 3 x give the same feature-cell
    targets, also for images padded to whole cells (15 x 30 images, 16 x
    32 padded, stride 4)."""
    torch.manual_seed(0)
    small = torch.full((1, 2, 15, 30), 255, dtype=torch.uint8)
    small[0, 0, 14, 3:20] = 0  # the last row: the padded cells' row
    small[0, 1, 2:9, 29] = 2  # the last column
    small[0, 1, 6, 7] = 1
    large = small.repeat_interleave(3, 2).repeat_interleave(3, 3)
    head = PVSegHead(in_channels=4, merge_classes=False)
    logits = head(torch.randn(1, 2, 4, 4, 8))
    losses = [head.loss(logits, labels, (15, 30), (16, 32))['loss_pv_seg']
              for labels in (small, large)]
    assert torch.allclose(*losses)
    cells = [class_masks(labels.flatten(0, 1), 3, (4, 8), False, cell)
             for labels, cell in ((small, (4, 4)), (large, (12, 12)))]
    assert torch.equal(*cells)
    assert cells[0][0, 0, 3, :5].tolist() == [1.0] * 5  # row 14 -> cell 3
    assert cells[0][1, 2, :3, 7].tolist() == [1.0] * 3  # column 29 -> 7
    assert cells[0].sum() == 5 + 3 + 1


def test_bev_targets_follow_the_elements():
    head = BEVSegHead(in_channels=4, pc_range=PC_RANGE, thickness=1)
    line = np.stack([np.linspace(-29, 29, 20), np.zeros(20),
                     np.zeros(20)], -1)
    masks = head.targets([MapElements([0], line[None])], (30, 60))
    assert masks.shape == (1, 1, 30, 60)
    rows = np.nonzero(masks[0, 0].numpy().any(1))[0]
    assert set(rows) <= {14, 15}  # y = 0 is between rows 14 and 15
    assert masks[0, 0].sum() >= 55


def test_seg_losses_fall():
    torch.manual_seed(0)
    bev_head = BEVSegHead(in_channels=4, pc_range=PC_RANGE)
    pv_head = PVSegHead(in_channels=4)
    bev, feats = torch.randn(1, 4, 10, 20), torch.randn(1, 2, 4, 4, 8)
    labels = [MapElements([2], np.array([[[-20.0, 5, 0], [20, 5, 0]]]))]
    semantic = torch.full((1, 2, 16, 32), 255, dtype=torch.uint8)
    semantic[0, 1, 8:, :] = 2
    optimizer = torch.optim.Adam(
        list(bev_head.parameters()) + list(pv_head.parameters()), 1e-2)
    first = None
    for _ in range(40):
        loss = (bev_head.loss(bev_head(bev), labels)['loss_bev_seg'] +
                pv_head.loss(pv_head(feats), semantic, (16, 32),
                             (16, 32))['loss_pv_seg'])
        first = float(loss.detach()) if first is None else first
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    assert float(loss.detach()) < 0.7 * first
