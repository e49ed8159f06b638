# Table III, "self-training without NeRF": the map model's own predictions,
# as Map-to-Ray Matching keeps them, are the next round's labels
# (PredictionLabeler; no rays, no MC-NeRF).
_base_ = ['../maprf_mc_nerf.py']
self_training = dict(labeler=dict(_delete_=True, type='PredictionLabeler'))
