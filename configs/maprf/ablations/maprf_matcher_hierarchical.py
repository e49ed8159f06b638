# Table V: MapTRv2's hierarchical matching against the previous round's
# label set instead of Map-to-Ray Matching.
_base_ = ['../maprf_mc_nerf.py']
self_training = dict(matcher=dict(_delete_=True, type='HierarchicalMatcher'))
