# The toy config with the test-only RankRecordHook (tests/rank_record_hook.py,
# imported with tests/ on PYTHONPATH): each process writes the frames it
# trained on and its final weights' digest to work_dir/frames_rank<r>.json.
_base_ = ['../../../configs/toy/toy_cpu.py']

custom_imports = dict(imports=['projects.maprf', 'rank_record_hook'],
                      allow_failed_imports=False)
custom_hooks = [dict(type='RankRecordHook')]
