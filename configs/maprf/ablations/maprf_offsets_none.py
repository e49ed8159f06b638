# Table IV: no auxiliary frames (only the frame's own rays) instead of +-2 s.
_base_ = ['../maprf_mc_nerf.py']
self_training = dict(rays=dict(aux_offsets=[]))
