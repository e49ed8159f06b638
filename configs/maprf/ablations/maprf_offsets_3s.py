# Table IV: auxiliary rays from the frames 3 s before and after instead of +-2 s.
_base_ = ['../maprf_mc_nerf.py']
self_training = dict(rays=dict(aux_offsets=[-3.0, 3.0]))
