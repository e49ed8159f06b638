# One round of self-training at CPU size (tools/make_labels.py nerf; the
# self-training hook reads the same section): Map-to-Ray Matching, the
# MC-NeRF with 4 frequency bands, trained one epoch over the training split
# on 512 labelled and 512 background rays per frame (its own and its
# +-2 s frames'), pseudo labels from 2048 evenly spaced labelled rays per
# frame. Sized for a round of the default world in about 10 minutes on 2
# cores; the measurements are in docs/self_training.md.
self_training = dict(
    matcher=dict(type='MapToRayMatcher'),
    rays=dict(aux_offsets=[-2.0, 2.0], labelled=512, background=512),
    nerf=dict(
        type='MCNeRF',
        encoding=dict(bands=4, min_wavelength=0.5, max_wavelength=20.0),
        radius=2.0, num_neighbours=8, near=0.3, far=35.0, step=0.3),
    nerf_train=dict(epochs=1.0, batch_frames=8, lr=3e-3),
    labeler=dict(type='NeRFLabeler', max_rays=2048, fallback='drop'),
    predict=dict(batch_size=4))
