# MapRF with the multi-view CPU variant of the MC-NeRF's job: the README
# main job with each round's pseudo labels from MultiViewLabeler (kept
# predictions moved onto their 2D instances' multi-view support, anchored
# to the previous round's labels; configs/_base_/self_training/
# multi_view_cpu.py) instead of a trained field.
_base_ = ['../maprf_synthetic.py']
self_training = dict(labeler=dict(_delete_=True, type='MultiViewLabeler'))
