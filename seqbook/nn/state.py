"""The running state of a recurrent model between two steps (the step API).

``state = model.initial_state(index, B)`` makes one, ``y, state = model.step(x, state)`` advances
it by one time step (``y`` is the prediction of the next input). A :class:`State` holds *every*
quantity the next step reads, as named arrays of shape (B, ·):

=================  ==============================================================================
model              arrays
=================  ==============================================================================
CTRNN, MTRNN       ``u`` potentials (B, N), ``a = f(u)`` activations (B, N), ``y`` the last output
                   (B, n_out; ``None`` before the first step — the first input is never mixed)
JordanCTRNN, RNNPB ``x_state`` the bottom sensory state (u_Bx with integration, a_Bx without;
                   ``None`` before the first step, which sets it from the first input as
                   ``forward`` does), ``context`` the bottom context state (u_Bc or a_Bc),
                   ``a`` bottom activations (B, n_x + n_c), ``h`` the last hidden layer,
                   ``h_clamp`` hidden values set for the next step (NaN = free; ``None``),
                   ``pb`` the parametric bias (B, n_pb), ``y`` the last prediction
=================  ==============================================================================

A state knows its model and refuses another one (``state.for_model(other)`` moves it to a model
of the same layout, e.g. a lesioned copy). ``state.copy()`` is independent, so a run can be
branched and resumed.

Example
-------
>>> import numpy as np
>>> from seqbook.nn import CTRNN
>>> net = CTRNN(2, 5, 2, tau=2.0, n_seq=1)
>>> state = net.initial_state(B=3)
>>> state
State(CTRNN, B=3, t=0: u (3, 5), a (3, 5), y None)
>>> y, state = net.step(np.zeros((3, 2)), state)
>>> y.shape, state.t
((3, 2), 1)
"""

from __future__ import annotations

import weakref

import numpy as np

__all__ = ["State"]


class State:
    """The whole state of one model for a batch of B runs, between two steps.

    Attributes
    ----------
    B : int
        Batch size (rows of every array).
    t : int
        Steps taken since ``initial_state``.
    names : tuple of str
        The arrays held (read them as attributes: ``state.u``, ``state.context``, ...).
    model : model or None
        The model the state belongs to (``None`` once that model is gone).
    """

    __slots__ = ("_arrays", "_model", "model_name", "t", "_vector", "__weakref__")

    def __init__(self, model, arrays: dict, *, t: int = 0, vector: str | None = None):
        self._model = weakref.ref(model)
        self.model_name = type(model).__name__
        self._arrays = dict(arrays)
        self.t = int(t)
        self._vector = vector

    # ----------------------------------------------------------------- access
    @property
    def model(self):
        return self._model()

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self._arrays)

    @property
    def B(self) -> int:
        for v in self._arrays.values():
            if v is not None:
                return int(v.shape[0])
        raise ValueError("empty state")  # pragma: no cover - every state holds an array

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        arrays = object.__getattribute__(self, "_arrays")
        if name in arrays:
            return arrays[name]
        raise AttributeError(
            f"a {self.model_name} state has no {name!r}; it holds {sorted(arrays)}"
        )

    def _set(self, name: str, value) -> None:
        """Engine use: replace an array."""
        self._arrays[name] = value

    def as_dict(self) -> dict[str, np.ndarray | None]:
        """Copies of every array (``None`` stays ``None``)."""
        return {k: None if v is None else np.array(v) for k, v in self._arrays.items()}

    # ----------------------------------------------------------------- copies
    def copy(self) -> State:
        """An independent copy (same model): branch a run and resume either copy."""
        model = self.model
        if model is None:
            raise ValueError("the model of this state no longer exists")
        return State(model, self.as_dict(), t=self.t, vector=self._vector)

    def for_model(self, model) -> State:
        """A copy owned by ``model``, which must have the same class and unit layout."""
        own = self.model
        if (
            own is None
            or type(model) is not type(own)
            or model._units_layout()[0] != own._units_layout()[0]
        ):
            raise ValueError(
                f"a {self.model_name} state can move only to a model of the same class and size, "
                f"got {type(model).__name__}"
            )
        for k, v in self._arrays.items():
            if v is not None and k != "y" and model._state_width(k) != v.shape[1]:
                raise ValueError(
                    f"state array {k!r} has width {v.shape[1]}, the model needs "
                    f"{model._state_width(k)}"
                )
        return State(model, self.as_dict(), t=self.t, vector=self._vector)

    # ----------------------------------------------------------------- as an array
    def __array__(self, dtype=None, copy=None):
        """The state vector of ``closed_loop_map()`` (CTRNN/MTRNN: the potentials ``u``)."""
        if self._vector is None:
            raise TypeError(
                f"a {self.model_name} state has no single state vector; read its arrays "
                f"{sorted(self._arrays)}"
            )
        v = self._arrays[self._vector]
        return np.array(v, dtype=dtype) if copy or dtype is not None else v

    def __getitem__(self, key):
        """Index the state vector (``state[:, units]``), as for the array it replaced."""
        return np.asarray(self)[key]

    def __setitem__(self, key, value) -> None:
        """Write into the state vector; the model updates what follows from it (a = f(u))."""
        np.asarray(self)[key] = value
        model = self.model
        if model is not None:
            model._refresh_state(self)

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of the state vector."""
        return np.asarray(self).shape

    def __repr__(self) -> str:
        parts = ", ".join(
            f"{k} {'None' if v is None else tuple(v.shape)}" for k, v in self._arrays.items()
        )
        return f"State({self.model_name}, B={self.B}, t={self.t}: {parts})"
