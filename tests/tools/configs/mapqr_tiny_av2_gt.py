# The tiny MapQR trained on the GT of a converted Argoverse 2 data root
# (tests/tools/test_create_data_av2.py: the replay written as a sensor log,
# converted by create_data.py av2): the real-data path end to end at a
# small image size. The data root, splits and GT files come from
# --cfg-options.
_base_ = [
    '../../../configs/_base_/default_runtime.py',
    '../../../configs/_base_/datasets/av2.py',
    '../../../configs/_base_/models/mapqr_tiny.py',
    '../../../configs/_base_/schedules/adamw_cosine.py'
]
pipeline = [dict(type='PackMapInputs', image_size=(48, 64))]
loader = dict(batch_size=2, num_workers=0, persistent_workers=False)
train_dataloader = dict(
    loader, dataset=dict(load_labels2d=False, supervised=True,
                         pipeline=pipeline))
val_dataloader = dict(loader, dataset=dict(pipeline=pipeline))
test_dataloader = val_dataloader
train_cfg = dict(max_epochs=1, val_interval=1)
