# Table III, "MapRF without Map-to-Ray Matching": the MC-NeRF is
# conditioned on the predictions kept by score and NMS alone
# (ConfidenceNMSMatcher), not on those the 2D labels' rays confirm.
_base_ = ['../maprf_mc_nerf.py']
self_training = dict(matcher=dict(_delete_=True, type='ConfidenceNMSMatcher'))
