"""The contract between the recurrent models and ``seqbook.dynamics``.

Every recurrent model in ``seqbook.nn`` offers ``model.closed_loop_map(...) -> ClosedLoop``: its
autonomous dynamics (closed loop: its own prediction fed back as input, no external input) written
as a map on the full internal state vector, batched over many states at once. ``seqbook.dynamics``
(fixed points, bifurcations, Lyapunov exponents) works on a ``ClosedLoop`` without knowing which
model is behind it.

Example
-------
>>> import numpy as np
>>> from seqbook.nn import CTRNN
>>> cl = CTRNN(2, 5, 2, tau=3.0).closed_loop_map()
>>> cl.n, sorted(cl.groups)
(5, ['all', 'hidden'])
>>> u = np.zeros((4, 5))
>>> cl.step(u).shape, cl.jacobian(u).shape
((4, 5), (4, 5, 5))
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ClosedLoop:
    """An autonomous discrete-time map ``x_{t+1} = step(x_t)`` on states of size ``n``.

    Attributes
    ----------
    step : callable
        ``step(x)`` with ``x`` of shape ``(B, n)`` returns the next states, shape ``(B, n)``.
    n : int
        Size of the state vector.
    groups : dict[str, ndarray of int]
        Named subnetworks: indices into the state vector (e.g. ``"slow"``, ``"fast"``, ``"io"``).
        Always contains ``"all"``.
    jacobian : callable, optional
        ``jacobian(x)`` with ``x`` of shape ``(B, n)`` returns ``d step / d x``, shape ``(B, n, n)``.
    sample_state : callable, optional
        ``sample_state(n_samples, rng)`` draws initial states, shape ``(n_samples, n)``.
    names : str
        What the state is (e.g. ``"membrane potentials u"``), for labels.
    """

    step: Callable[[np.ndarray], np.ndarray]
    n: int
    groups: dict[str, np.ndarray] = field(default_factory=dict)
    jacobian: Callable[[np.ndarray], np.ndarray] | None = None
    sample_state: Callable[[int, np.random.Generator], np.ndarray] | None = None
    names: str = "state"

    def __post_init__(self):
        if not isinstance(self.n, (int, np.integer)) or self.n < 1:
            raise ValueError(f"ClosedLoop.n must be a positive integer, got {self.n!r}")
        groups = {k: np.asarray(v, dtype=int) for k, v in self.groups.items()}
        for k, idx in groups.items():
            if idx.ndim != 1 or (idx.size and (idx.min() < 0 or idx.max() >= self.n)):
                raise ValueError(
                    f"group {k!r} must be a 1-D array of indices in [0, {self.n}), got {idx!r}"
                )
        groups.setdefault("all", np.arange(self.n))
        self.groups = groups

    def subnet(self, name_or_index) -> np.ndarray:
        """Indices of a subnetwork given by group name or an index array."""
        if isinstance(name_or_index, str):
            if name_or_index not in self.groups:
                raise ValueError(
                    f"unknown subnetwork {name_or_index!r}: expected one of {sorted(self.groups)}"
                )
            return self.groups[name_or_index]
        idx = np.asarray(name_or_index, dtype=int).ravel()
        if idx.size == 0 or idx.min() < 0 or idx.max() >= self.n:
            raise ValueError(
                f"subnet indices must be non-empty and lie in [0, {self.n}), got {idx.tolist()}"
            )
        return idx
