"""Re-export stub: the argument checkers live in :mod:`seqbook._checks` (one module for the library)."""

from seqbook._checks import (  # noqa: F401
    DTYPES,
    check_dtype,
    check_finite_array,
    check_int,
    check_mask01,
    check_mix,
    check_tau,
    check_units,
    check_weights,
)
