# Table IV: auxiliary rays from the frames 4 s before and after instead of +-2 s.
_base_ = ['../maprf_mc_nerf.py']
self_training = dict(rays=dict(aux_offsets=[-4.0, 4.0]))
