# The paper's MapQR + IPM baseline on Argoverse 2: the same recipe trained
# on elevation-IPM weak labels, made from the training split's 2D labels
# before training starts if the file does not exist (tools/train.py). The
# ground's height comes from the data root (the AV2 ego origin is about
# 0.33 m above the ground; the converter records it).
_base_ = ['./mapqr_r50_av2_3d_6e_gt.py']

label_set = dict(generator=dict(type='IPMLabeler', mode='elevation'))
train_dataloader = dict(dataset=dict(label_file={{_base_.ipm_label_file}},
                                     supervised=False))
