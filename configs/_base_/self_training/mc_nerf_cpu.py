# One round of self-training at CPU size (tools/make_labels.py nerf; the
# self-training hook reads the same section): Map-to-Ray Matching, the
# MC-NeRF with 4 frequency bands and the density prior (0.5 m), trained one
# epoch over the training split on 512 labelled and 512 background rays per
# frame (its own and its +-2 s frames'), pseudo labels from 2048 evenly
# spaced labelled rays per frame. Auxiliary frames are at least 4 m away
# where the ego stood still (as the IPM labels'); what this section does
# not state is the default of projects/maprf/self_training/settings.py.
# F1's offsets are held to 1 cm: with the GT elements as conditions, one
# CPU epoch of F1 moved the neural points away from the truth (pseudo
# labels 0.617 untrained, 0.356 trained with offsets up to 1 m, 0.622
# with 1 cm). A round's stages on the default world
# took 30 minutes on 2 cores (aim 10). Measurements: docs/benchmarks.md
# ("Self-training: one round", "Self-training: the loop").
self_training = dict(
    matcher=dict(type='MapToRayMatcher'),
    rays=dict(labelled=512, background=512),
    nerf=dict(
        type='MCNeRF',
        encoding=dict(bands=4, min_wavelength=0.5, max_wavelength=20.0),
        radius=2.0, num_neighbours=8, near=0.3, far=35.0, step=0.3,
        prior_width=0.5, max_offset=0.01),
    nerf_train=dict(epochs=1.0, batch_frames=8, optimizer=dict(lr=3e-3)),
    labeler=dict(type='NeRFLabeler', max_rays=2048, min_density=0.1,
                 fallback='drop'),
    predict=dict(batch_size=4))
