# One round of self-training at CPU size with the multi-view CPU variant
# of the MC-NeRF's job (MultiViewLabeler, docs/self_training.md,
# "Multi-view fitting"): Map-to-Ray Matching keeps the predictions, each is
# moved by the rigid offset its 2D instance's labels in the frame and its
# auxiliary frames (+-2 s, at least 4 m away) support best, anchored to the
# instance's elements in the previous round's label set (the elevation-IPM
# labels in round 1); an instance keeps its previous elements where no
# kept prediction explains it or where the views support them better.
# No field is trained.
_base_ = ['./mc_nerf_cpu.py']
self_training = dict(labeler=dict(_delete_=True, type='MultiViewLabeler'))
