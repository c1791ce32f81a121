"""The model contract: what every recurrent model in ``seqbook.nn`` offers.

:class:`RecurrentModel` writes it down as a :class:`typing.Protocol`. ``CTRNN``, ``JordanCTRNN``,
``RNNPB`` and ``MTRNN`` satisfy it, and ``tests/test_model_contract.py`` checks every model against
it — signatures *and* behaviour (stepping equals ``forward``, a checkpoint round-trips, the
gradient equals finite differences, ...). A new engine (chapters 06 and 12) subclasses
``seqbook.nn._base.ModelBase``, which brings the shared half (checkpoints, ``__repr__``,
``generate``, the recognition loop, the step-API plumbing, ``lesioned``, ``add_sequences``), and
writes its forward pass, BPTT, ``step`` and the unit layout; then it is added to the contract
test's list of models.

Example
-------
>>> from seqbook.nn import CTRNN, RNNPB
>>> from seqbook.nn.contract import RecurrentModel, satisfies_contract
>>> isinstance(CTRNN(2, 4, 2), RecurrentModel)
True
>>> satisfies_contract(RNNPB(2, 4, 3, 2))
[]
"""

from __future__ import annotations

import inspect
from typing import Any, Protocol, runtime_checkable

import numpy as np

from seqbook.nn.batch import Batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.state import State

__all__ = ["CONTRACT_METHODS", "RecurrentModel", "satisfies_contract"]


@runtime_checkable
class RecurrentModel(Protocol):
    """A trainable recurrent model with hand-written BPTT.

    Attributes
    ----------
    params : dict[str, ndarray]
        Every trainable array, named after the maths (``W``, ``W_in``, ``c0``, ``rho``, ...);
        optimisers update it in place.
    dtype : numpy.dtype
        float32 or float64.
    n_in, n_out : int
        Input and output (prediction) sizes.
    n_seq : int
        Training sequences (rows of the per-sequence ``c0`` / ``rho``).
    c0_units : ndarray of int
        Units with a learned initial state.
    config : dict
        JSON-serialisable constructor arguments (a checkpoint stores them).
    """

    params: dict[str, np.ndarray]
    dtype: np.dtype
    n_in: int
    n_out: int
    n_seq: int
    c0_units: np.ndarray
    config: dict

    # --- training
    def loss_and_grad(
        self, batch: Batch, mix=0.0, feedback_grad: str = "exact"
    ) -> tuple[float, dict[str, np.ndarray]]:
        """Loss on ``batch`` and its BPTT gradient, same keys and shapes as ``params``."""

    def loss(self, batch: Batch, mix=0.0) -> float:
        """The loss alone."""

    def add_sequences(self, n: int = 1) -> np.ndarray:
        """Grow ``c0`` / ``rho`` by ``n`` neutral rows; returns their indices."""

    # --- running
    def forward(self, inputs, index=None, *args, **kwargs) -> dict:
        """Run on inputs (B, T, n_in) with ``mix``; a dict with at least ``"y"`` (B, T, n_out)."""

    def generate(self, x0, steps: int, index=None, **init) -> dict:
        """Closed loop from the first input ``x0`` (B, n_in); a dict with ``"y"``."""

    def initial_state(
        self, index=None, B: int | None = None, *, c0=None, pb=None, context=None
    ) -> State:
        """The state before the first step (see :mod:`seqbook.nn.state`)."""

    def step(self, x, state: State, *, mix=None) -> tuple[np.ndarray, State]:
        """One step: ``(prediction of the next input (B, n_out), next state)``."""

    # --- hooks on units
    def unit_groups(self) -> dict[str, np.ndarray]:
        """Named unit groups (indices into the model's flat unit numbering)."""

    def get_units(self, state: State, group, what: str = "a") -> np.ndarray:
        """A group's activations or potentials in ``state``."""

    def set_units(self, state: State, group, values, what: str = "a") -> State:
        """Overwrite a group's values in ``state`` (clamping, noise)."""

    def lesioned(self, cut=()) -> Any:
        """A copy with connections between groups cut."""

    # --- recognition and dynamics
    def infer_initial_state(
        self,
        observed,
        mask=None,
        iterations: int = 200,
        lr: float = 0.05,
        closed_loop: bool = False,
        optimizer: str = "adam",
        c0_init=None,
        *,
        return_path: bool = False,
        index=None,
    ):
        """Search ``c0`` of observed sequences with the weights frozen."""

    def closed_loop_map(self, *args, **kwargs) -> ClosedLoop:
        """The autonomous map on the full state (for ``seqbook.dynamics``)."""

    # --- persistence
    def to_checkpoint(self) -> tuple[dict[str, np.ndarray], dict]:
        """``(arrays, meta)`` for :func:`seqbook.io.save`."""

    @classmethod
    def from_checkpoint(cls, arrays: dict[str, np.ndarray], meta: dict) -> Any:
        """The inverse of :meth:`to_checkpoint`."""

    def save(self, path) -> Any:
        """Write a checkpoint (npz + JSON, no pickle)."""

    @classmethod
    def load(cls, path) -> Any:
        """Read a checkpoint written by :meth:`save`."""


#: the methods of the contract, with their required keyword-only parameters
CONTRACT_METHODS: dict[str, tuple[str, ...]] = {
    "loss_and_grad": (),
    "loss": (),
    "add_sequences": (),
    "forward": (),
    "generate": (),
    "initial_state": ("c0", "pb", "context"),
    "step": ("mix",),
    "unit_groups": (),
    "get_units": (),
    "set_units": (),
    "lesioned": (),
    "infer_initial_state": ("return_path",),
    "closed_loop_map": (),
    "to_checkpoint": (),
    "from_checkpoint": (),
    "save": (),
    "load": (),
}


def satisfies_contract(model) -> list[str]:
    """What ``model`` lacks of the contract (an empty list: nothing).

    Checks the attributes, that every method exists and is callable, and that the keyword-only
    parameters of the step API and of the recognition path are there.
    """
    missing = []
    for attr in ("params", "dtype", "n_in", "n_out", "n_seq", "c0_units", "config"):
        if not hasattr(model, attr):
            missing.append(f"attribute {attr}")
    if hasattr(model, "params") and not (
        isinstance(model.params, dict)
        and all(isinstance(v, np.ndarray) for v in model.params.values())
    ):
        missing.append("params must be a dict of ndarrays")
    for name, kwonly in CONTRACT_METHODS.items():
        fn = getattr(model, name, None)
        if not callable(fn):
            missing.append(f"method {name}")
            continue
        sig = inspect.signature(fn)
        for p in kwonly:
            if (
                p not in sig.parameters
                or sig.parameters[p].kind is not inspect.Parameter.KEYWORD_ONLY
            ):
                missing.append(f"{name}(..., *, {p}=...)")
    if type(model).__repr__ is object.__repr__:
        missing.append("__repr__")
    return missing
