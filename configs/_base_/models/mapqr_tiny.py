# MapQR's components at CPU size: ResNet-18 at half width (stride-4 FPN
# level, 64 channels), one encoder layer on a 25 x 50 BEV grid (1.2 m),
# 4 pillar points with a 2 x 2 kernel, 30 queries, 3 decoder layers, no PV
# head. Sized by measurement on 2 cores (docs/benchmarks.md).
_base_ = ['./mapqr_r50.py']
embed_dims = 64

model = dict(
    # strides 4 to 16: 112 x 63 images padded to 112 x 64
    data_preprocessor=dict(pad_size_divisor=16),
    backbone=dict(depth=18, base_channels=32, out_indices=(0, 1, 2),
                  frozen_stages=-1, norm_eval=False),
    neck=dict(in_channels=[32, 64, 128], out_channels=embed_dims),
    bev_encoder=dict(
        embed_dims=embed_dims, bev_size=(25, 50), num_layers=1, num_heads=4,
        heights=[-2.0, -1.0, 0.0, 1.0], kernel_size=(2, 2),
        ffn_dims=2 * embed_dims, chunk_size=None),
    head=dict(
        embed_dims=embed_dims, num_queries=30, reg_dims=2 * embed_dims,
        decoder=dict(num_layers=3, num_heads=4, ffn_dims=2 * embed_dims)),
    bev_seg_head=dict(in_channels=embed_dims, thickness=1),
    pv_seg_head=None)
# only the stride-4 FPN level feeds the BEV encoder: the other levels get
# no gradient, which DDP must be told
find_unused_parameters = True
