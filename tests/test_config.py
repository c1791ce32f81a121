import numpy as np
import pytest

from seqbook import config


def test_scale_default_and_values(monkeypatch):
    monkeypatch.delenv("SEQBOOK_SCALE", raising=False)
    assert config.scale() == "book"
    for s in ("quick", "book", "paper"):
        monkeypatch.setenv("SEQBOOK_SCALE", s)
        assert config.scale() == s


def test_scale_rejects_unknown(monkeypatch):
    monkeypatch.setenv("SEQBOOK_SCALE", "fast")
    with pytest.raises(ValueError, match="'quick', 'book', 'paper'"):
        config.scale()


def test_by_scale(monkeypatch):
    monkeypatch.setenv("SEQBOOK_SCALE", "quick")
    assert config.by_scale(1, 2, 3) == 1
    assert config.by_scale(1, 2, 3, "paper") == 3
    with pytest.raises(ValueError, match="unknown scale"):
        config.by_scale(1, 2, 3, "huge")


def test_rng_is_deterministic_and_passes_generators_through():
    a = config.rng(7).normal(size=5)
    b = config.rng(7).normal(size=5)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, config.rng(8).normal(size=5))
    g = np.random.default_rng(1)
    assert config.rng(g) is g


@pytest.mark.parametrize("bad", [1.5, "3", -1, True])
def test_rng_rejects_bad_seeds(bad):
    with pytest.raises((TypeError, ValueError)):
        config.rng(bad)


def test_deprecation_warnings_from_seqbook_are_errors():
    import warnings

    with pytest.raises(DeprecationWarning):
        warnings.warn_explicit("old API", DeprecationWarning, "seqbook/x.py", 1, module="seqbook.x")
