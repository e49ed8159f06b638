# The tiny MapQR trained on elevation-IPM weak labels (the paper's MapQR +
# IPM baseline, round 0 of self-training). The label set is made from the
# training split's 2D labels before training starts if the file does not
# exist (tools/train.py); no 3D GT is read in training.
_base_ = ['./mapqr_tiny_synthetic_gt.py']

label_set = dict(generator=dict(type='IPMLabeler', mode='elevation'))
train_dataloader = dict(dataset=dict(label_file={{_base_.ipm_label_file}},
                                     supervised=False))
