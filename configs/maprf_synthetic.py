# MapRF end to end at CPU size on the embedded synthetic world (the README's
# main job): the tiny MapQR trained 8 epochs on elevation-IPM weak labels
# (round 0), then 3 self-training rounds. Each round predicts the training
# split, keeps the predictions the 2D labels' rays confirm (Map-to-Ray
# Matching), moves each onto where its 2D instance's labels in the frame
# and its auxiliary frames agree, anchored to the previous round's labels
# (MultiViewLabeler: the multi-view CPU variant of the MC-NeRF's job,
# configs/_base_/self_training/multi_view_cpu.py), keeps per instance the
# better-supported of the new and the previous label, and fine-tunes the
# map model 2 epochs on them. The paper's field instead:
# configs/maprf/maprf_mc_nerf.py.
# No 3D GT is read in training.
# Report: work_dirs/maprf_synthetic/self_training/report.md, curves.png.
_base_ = ['./maprf/maprf_mc_nerf.py']
self_training = dict(labeler=dict(_delete_=True, type='MultiViewLabeler'))
