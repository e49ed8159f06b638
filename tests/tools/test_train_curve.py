"""The learning curve read from a log: training minutes without the
validation passes, also when an epoch's last iteration is not logged."""
import json
import subprocess
import sys

LOG = """\
2026/12/13 20:00:00 - mmengine - INFO - Checkpoints will be saved to w.
2026/12/13 20:03:00 - mmengine - INFO - Epoch(train) [1][40/40]  loss: 1
2026/12/13 20:04:00 - mmengine - INFO - Epoch(val) [1][8/8]    \
chamfer/bev/mAP: 0.2000  chamfer/3d/mAP: 0.1500
2026/12/13 20:05:00 - mmengine - INFO - Epoch(train) [2][20/40]  loss: 1
2026/12/13 20:07:00 - mmengine - INFO - Epoch(train) [2][40/40]  loss: 1
2026/12/13 20:07:30 - mmengine - INFO - Epoch(val) [2][8/8]    \
chamfer/bev/mAP: 0.4000  chamfer/3d/mAP: 0.3500
2026/12/13 20:09:30 - mmengine - INFO - Epoch(train) [3][20/30]  loss: 1
2026/12/13 20:10:00 - mmengine - INFO - Epoch(val) [3][8/8]    \
chamfer/bev/mAP: 0.5000  chamfer/3d/mAP: 0.4500
"""


def test_curve_without_validation_time(repo_root, tmp_path):
    log = tmp_path / 'run.log'
    log.write_text(LOG)
    proc = subprocess.run(
        [sys.executable, f'{repo_root}/tools/train_curve.py', str(log)],
        capture_output=True, text=True, check=True)
    points = [json.loads(line) for line in proc.stdout.splitlines()]
    assert points == [
        dict(epoch=1, minutes=3.0, mAP_bev=0.2, mAP_3d=0.15),
        dict(epoch=2, minutes=6.0, mAP_bev=0.4, mAP_3d=0.35),
        # the epoch's last iteration (30) is not logged: its last line counts
        dict(epoch=3, minutes=8.0, mAP_bev=0.5, mAP_3d=0.45),
    ]
