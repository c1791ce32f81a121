"""seqbook.compare — every model of the book on the common tasks of chapter 13.

- :mod:`seqbook.compare.adapters`: one learn / generate / recognise interface over the
  self-organising memory and the recurrent nets (:data:`MODELS`, :func:`make`, :func:`register`);
- :mod:`seqbook.compare.faults`: dead units as weight masks;
- :mod:`seqbook.compare.metrics`: generation error, the branch taken at an ambiguous state,
  the branch frequencies of a stochastic task.

The tasks are in :mod:`seqbook.tasks.benchmarks`; the experiment that fills the table is
:mod:`seqbook.experiments.comparison`.
"""

from seqbook.compare.adapters import (
    MODELS,
    Budget,
    CannotRepresent,
    ModelAdapter,
    NetAdapter,
    Scaler,
    make,
    register,
)
from seqbook.compare.faults import dead_units_copy
from seqbook.compare.metrics import (
    ambiguity_success,
    branch_visits,
    desired,
    generation_error,
    transition_error,
)

__all__ = [
    "MODELS",
    "Budget",
    "CannotRepresent",
    "ModelAdapter",
    "NetAdapter",
    "Scaler",
    "ambiguity_success",
    "branch_visits",
    "dead_units_copy",
    "desired",
    "generation_error",
    "make",
    "register",
    "transition_error",
]
