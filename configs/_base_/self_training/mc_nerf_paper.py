# The paper's MC-NeRF settings (Sec. IV-A): 387-d frequency encoding (64
# bands), 64-d features, 8-d embeddings, samples every 0.3 m to 35 m, batch
# 24, AdamW 4.5e-4 with cosine decay, 2 epochs (Argoverse 2; nuScenes: 8),
# every labelled pixel rendered for the pseudo labels. For GPUs.
_base_ = ['./mc_nerf_cpu.py']
self_training = dict(
    rays=dict(labelled=4096, background=4096),
    nerf=dict(encoding=dict(bands=64, min_wavelength=1.0,
                            max_wavelength=1e4),
              max_offset=1.0),  # F1 free to move the points (Eq. 3)
    nerf_train=dict(epochs=2.0, batch_frames=24, optimizer=dict(lr=4.5e-4)),
    labeler=dict(max_rays=None))
