"""Weight initialisers. Every one takes ``rng: numpy.random.Generator`` and a ``dtype``.

Public names
------------
``uniform, normal, glorot_uniform, scaled_recurrent``

Example
-------
>>> import numpy as np
>>> W = glorot_uniform((3, 4), np.random.default_rng(0))
>>> W.shape, bool(np.abs(W).max() <= np.sqrt(6 / 7))
((3, 4), True)
"""

from __future__ import annotations

import numpy as np


def uniform(shape, low: float, high: float, rng: np.random.Generator, dtype=np.float64):
    """Uniform entries in ``[low, high)``."""
    if not high > low:
        raise ValueError(f"need high > low, got low={low!r}, high={high!r}")
    return rng.uniform(low, high, size=shape).astype(dtype)


def normal(shape, std: float, rng: np.random.Generator, dtype=np.float64):
    """Normal entries with mean 0 and standard deviation ``std``."""
    if not std >= 0:
        raise ValueError(f"std must be >= 0, got {std!r}")
    return (std * rng.standard_normal(size=shape)).astype(dtype)


def glorot_uniform(shape, rng: np.random.Generator, gain: float = 1.0, dtype=np.float64):
    """Glorot/Xavier uniform for a ``(fan_out, fan_in)`` matrix: limit ``gain sqrt(6/(in+out))``."""
    fan_out, fan_in = shape
    limit = gain * np.sqrt(6.0 / (fan_in + fan_out))
    return uniform(shape, -limit, limit, rng, dtype)


def scaled_recurrent(n: int, rng: np.random.Generator, radius: float = 1.0, dtype=np.float64):
    """Square normal matrix scaled to spectral radius about ``radius`` (std ``radius / sqrt(n)``)."""
    return normal((n, n), radius / np.sqrt(n), rng, dtype)
