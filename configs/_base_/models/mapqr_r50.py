# MapQR (paper, Sec. IV-A, "Implementation Details"; docs/architecture.md,
# "Paper to code"): ResNet-50 C5 + FPN (one level, 256 channels), a 3-layer
# BEVFormer encoder with height-kernel attention on a 100 x 200 BEV grid
# (0.3 m), 100 instance queries of 20 3D points, 6 scatter-and-gather
# decoder layers, BEV and PV segmentation heads.
# Not here (yet): MapTRv2's one-to-many query group (MapQR: 100 + 600
# queries, GT repeated 6 times) and GridMask augmentation.
pc_range = [-30.0, -15.0, -5.0, 30.0, 15.0, 3.0]
embed_dims = 256

model = dict(
    type='MapQR',
    data_preprocessor=dict(type='MapDataPreprocessor', pad_size_divisor=32),
    backbone=dict(
        type='ResNet', depth=50, out_indices=(3, ), frozen_stages=1,
        norm_eval=True),
    neck=dict(type='FPN', in_channels=[2048], out_channels=embed_dims),
    bev_encoder=dict(
        type='BEVFormerEncoder',
        embed_dims=embed_dims,
        bev_size=(100, 200),
        pc_range=pc_range,
        num_layers=3,
        num_heads=8,
        num_points=4,
        heights=[-4.5, -3.5, -2.5, -1.5, -0.5, 0.5, 1.5, 2.5],
        kernel_size=(2, 4),
        num_cams=2,
        ffn_dims=512,
        dropout=0.1,
        # bounds the sampled features (about 2.6 GB per chunk at batch 4;
        # None: all 20000 queries at once, about 10 GB per layer)
        chunk_size=5000),
    head=dict(
        type='MapHead',
        num_classes=3,
        embed_dims=embed_dims,
        num_queries=100,
        num_points=20,
        num_dims=3,
        pc_range=pc_range,
        decoder=dict(
            type='InstancePointDecoder', num_layers=6, num_heads=8,
            num_samples=4, ffn_dims=512, dropout=0.1),
        assigner=dict(type='MapHungarianAssigner', cls_weight=2.0,
                      pts_weight=5.0),
        reg_dims=512,
        loss_weights=dict(cls=2.0, pts=5.0, dir=0.005),
        max_elements=50),
    bev_seg_head=dict(
        type='BEVSegHead', in_channels=embed_dims, pc_range=pc_range,
        merge_classes=True, thickness=3, pos_weight=4.0, loss_weight=1.0),
    pv_seg_head=dict(
        type='PVSegHead', in_channels=embed_dims, merge_classes=True,
        pos_weight=1.0, loss_weight=2.0))
