"""The refactored robots and tutors reproduce the stored reference outputs bit for bit."""

from __future__ import annotations

import numpy as np
import pytest
from _reference_outputs import PATH, compute

from seqbook import io


@pytest.fixture(scope="module")
def stored_and_now():
    stored, _ = io.load(PATH)
    return stored, compute()


def test_same_keys(stored_and_now):
    stored, now = stored_and_now
    assert sorted(stored) == sorted(now)


def test_bit_identical(stored_and_now):
    stored, now = stored_and_now
    differ = [k for k in stored if not np.array_equal(stored[k], now[k])]
    assert not differ, f"arrays that changed: {differ}"
    dtypes = [k for k in stored if stored[k].dtype != now[k].dtype]
    assert not dtypes, f"arrays whose dtype changed: {dtypes}"
