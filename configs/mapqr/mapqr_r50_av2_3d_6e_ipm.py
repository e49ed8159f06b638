# The paper's MapQR + IPM baseline on Argoverse 2: the same recipe trained
# on elevation-IPM weak labels, made from the 2D labels on first use (the
# AV2 ego origin is about 0.33 m above the ground).
_base_ = ['./mapqr_r50_av2_3d_6e_gt.py']

train_dataloader = dict(
    dataset=dict(
        label_file={{_base_.ipm_label_file}},
        label_generator=dict(type='IPMLabeler', mode='elevation',
                             ground_height=-0.33)))
