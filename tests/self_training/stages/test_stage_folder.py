"""StageFolder: a stage is reused only with the same settings and files."""
from projects.maprf.self_training.stages import StageFolder


def test_done_only_with_same_settings_and_files(tmp_path):
    stages = StageFolder(str(tmp_path / 'labels.json.round'))
    assert stages.done('match', dict(a=1)) is None
    (tmp_path / 'labels.json.round' / 'matches.json').write_text('{}')
    report = stages.finish('match', dict(a=1, b=[1, 2]), ['matches.json'],
                           dict(kept=3))
    assert report == dict(kept=3)
    assert stages.done('match', dict(a=1, b=[1, 2])) == dict(kept=3)
    assert stages.done('match', dict(a=2, b=[1, 2])) is None
    (tmp_path / 'labels.json.round' / 'matches.json').unlink()
    assert stages.done('match', dict(a=1, b=[1, 2])) is None
