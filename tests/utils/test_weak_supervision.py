"""The weak-supervision scope: entered and left, nested, left on an error,
and ended out of order (a generator's scope closed after a later one)."""
import pytest

from projects.maprf.utils import active_weak_supervision, weak_supervision


def test_scopes_nest_and_end_on_errors():
    assert active_weak_supervision() is None
    with weak_supervision('round 1'):
        assert active_weak_supervision() == 'round 1'
        with pytest.raises(KeyError):
            with weak_supervision('IPMLabeler'):
                assert active_weak_supervision() == 'IPMLabeler'
                raise KeyError('x')
        assert active_weak_supervision() == 'round 1'
    assert active_weak_supervision() is None


def test_a_scope_may_end_before_a_later_one():
    first, second = weak_supervision('first'), weak_supervision('second')
    first.__enter__()
    second.__enter__()
    first.__exit__(None, None, None)
    assert active_weak_supervision() == 'second'
    second.__exit__(None, None, None)
    assert active_weak_supervision() is None
