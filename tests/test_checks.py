"""The library's one validation module, seqbook._checks: kinds are TypeErrors, values ValueErrors,
and every message names the argument, what was expected and what came."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook import _checks as C


def test_integers():
    assert C.check_integer("n", np.int64(3), minimum=1) == 3
    assert type(C.check_integer("n", np.int64(3))) is int
    with pytest.raises(TypeError, match=r"n must be an integer, got float 2.0"):
        C.check_integer("n", 2.0)
    with pytest.raises(TypeError, match=r"n must be an integer, got bool True"):
        C.check_integer("n", True)
    with pytest.raises(ValueError, match=r"K must be an integer in \[1, 5\], got 7"):
        C.check_integer("K", 7, minimum=1, maximum=5)
    with pytest.raises(ValueError, match=r"depth must be an integer >= 0, got -1"):
        C.check_integer("depth", -1, minimum=0)
    # the models' historical checker: one exception type
    with pytest.raises(ValueError, match=r"n_pb must be an integer >= 1, got 0"):
        C.check_int("n_pb", 0)


def test_scalars_and_ranges():
    assert C.check_scalar("tau", 2, minimum=1.0) == 2.0
    assert C.check_scalar("x", np.float32(0.5)) == 0.5
    assert C.check_scalar("x", np.array(1.5)) == 1.5
    assert C.check_positive("eta", 0.1) == 0.1
    assert C.check_nonnegative("noise", 0) == 0.0
    with pytest.raises(ValueError, match=r"eta must be a finite number > 0, got 0"):
        C.check_positive("eta", 0)
    with pytest.raises(ValueError, match=r"noise must be a finite number >= 0, got nan"):
        C.check_nonnegative("noise", float("nan"))
    with pytest.raises(ValueError, match=r"a must be a finite number, got inf"):
        C.check_scalar("a", np.inf)
    with pytest.raises(TypeError, match=r"a must be a real number, got str '1'"):
        C.check_scalar("a", "1")
    with pytest.raises(TypeError, match=r"a must be a real number, got bool"):
        C.check_scalar("a", False)
    with pytest.raises(ValueError, match=r"momentum must be a finite number in \[0, 1\), got 1"):
        C.check_in_range("momentum", 1, 0, 1, closed="left")
    assert C.check_in_range("beta", 1, 0, 1) == 1.0
    with pytest.raises(ValueError, match=r"a_min must be a finite number in \(0, 2\], got 0"):
        C.check_in_range("a_min", 0, 0, 2, closed="right")
    with pytest.raises(ValueError, match=r"closed must be one of"):
        C.check_in_range("x", 0.5, 0, 1, closed="open")


def test_bool_choice_and_generator():
    assert C.check_bool("closed", np.bool_(True)) is True
    with pytest.raises(TypeError, match=r"closed must be True or False, got int 1"):
        C.check_bool("closed", 1)
    assert C.check_choice("scaling", "none", ("minmax", "none")) == "none"
    with pytest.raises(ValueError, match=r"scaling must be one of \['minmax', 'none'\], got 'max'"):
        C.check_choice("scaling", "max", ("minmax", "none"))
    with pytest.raises(ValueError, match=r"must be one of"):
        C.check_choice("kind", [1], ("a",))  # unhashable: still a clear ValueError
    rng = np.random.default_rng(0)
    assert C.check_generator("rng", rng) is rng
    with pytest.raises(TypeError, match=r"rng must be a numpy.random.Generator .* got int"):
        C.check_generator("rng", 0)


def test_arrays():
    x = C.check_finite_array("q", [[0.0, 1.0, 2.0]], shape=(..., 3))
    assert x.shape == (1, 3)
    assert C.check_finite_array("q", np.zeros((2, 4, 3)), shape=(..., 3)).shape == (2, 4, 3)
    with pytest.raises(ValueError, match=r"q must have shape \(\.\.\., 8\), got \(3, 7\)"):
        C.check_finite_array("q", np.zeros((3, 7)), shape=(..., 8))
    with pytest.raises(
        ValueError, match=r"x must have 2 or 3 dimensions \(2-D/3-D\), got shape \(4,\)"
    ):
        C.check_finite_array("x", np.zeros(4), ndim=(2, 3))
    with pytest.raises(
        ValueError, match=r"inputs must have 3 dimensions \(\?x\?x2\), got shape \(5, 2\)"
    ):
        C.check_finite_array("inputs", np.zeros((5, 2)), ndim=3, shape=(None, None, 2))
    with pytest.raises(ValueError, match=r"x must have shape \(2, \?\), got \(2,\)"):
        C.check_finite_array("x", np.zeros(2), shape=(2, None))
    bad = np.zeros((2, 3))
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"x must be finite, got nan at index \(1, 2\)"):
        C.check_finite_array("x", bad)
    with pytest.raises(ValueError, match=r"x must be a numeric array"):
        C.check_finite_array("x", ["a", "b"])


def test_weights_masks_and_indices():
    w = C.check_weights("weights", [[0, 1.5]], (1, 2))
    assert w.dtype == np.float64
    with pytest.raises(
        ValueError, match=r"weights must be finite and >= 0 .* got -0.5 at index \(0, 1\)"
    ):
        C.check_weights("weights", [[0, -0.5]], (1, 2))
    with pytest.raises(ValueError, match=r"weights must have shape \(1, 3\), got \(1, 2\)"):
        C.check_weights("weights", [[0, 1]], (1, 3))
    with pytest.raises(ValueError, match=r"mask must contain only 0 and 1"):
        C.check_mask01("mask", [0.5], (1,))
    assert C.check_indices("subnet", [3, 1], 4).tolist() == [1, 3]
    assert C.check_indices("subnet", [3, 1], 4, sort=False).tolist() == [3, 1]
    assert C.check_indices("m", np.array([True, False, True]), 3).tolist() == [0, 2]
    assert C.check_indices("m", [1, 1, 0], 3, allow_duplicates=True).tolist() == [0, 1]
    with pytest.raises(ValueError, match=r"subnet indices must lie in \[0, 4\), got \[0, 4\]"):
        C.check_indices("subnet", [0, 4], 4)
    with pytest.raises(ValueError, match=r"subnet indices must be distinct, got \[1, 1\]"):
        C.check_indices("subnet", [1, 1], 4)
    with pytest.raises(ValueError, match=r"subnet must name at least one index"):
        C.check_indices("subnet", [], 4, allow_empty=False)
    with pytest.raises(
        TypeError, match=r"subnet must be a bool mask of shape \(4,\) or 1-D integer"
    ):
        C.check_indices("subnet", [0.5], 4)
    with pytest.raises(ValueError, match=r"as a bool mask must have shape \(4,\)"):
        C.check_indices("subnet", [True], 4)


def test_nn_checks_is_a_stub_of_the_shared_module():
    from seqbook.nn import _checks as nn_checks

    for name in ("check_finite_array", "check_int", "check_mix", "check_tau", "check_units"):
        assert getattr(nn_checks, name) is getattr(C, name)


@pytest.mark.parametrize("module", ["seqbook.analysis._checks", "seqbook.dynamics._checks"])
def test_the_package_checkers_speak_with_the_shared_messages(module):
    """analysis/ and dynamics/ keep only their own shapes; the rest is the shared module's."""
    import importlib

    M = importlib.import_module(module)

    def message(fn, *args, **kw):
        with pytest.raises((TypeError, ValueError)) as info:
            fn(*args, **kw)
        return info.type, str(info.value)

    assert message(M.positive_int, 1, "n", minimum=2) == message(C.check_integer, "n", 1, minimum=2)
    assert message(M.positive_int, 2.0, "n") == message(C.check_integer, "n", 2.0, minimum=1)
    if hasattr(M, "nonnegative_float"):
        assert message(M.nonnegative_float, -1.0, "tol") == message(
            C.check_nonnegative, "tol", -1.0
        )
        assert message(M.nonnegative_float, "a", "tol") == message(C.check_nonnegative, "tol", "a")
    if hasattr(M, "check_rng"):
        assert message(M.check_rng, 0) == message(C.check_generator, "rng", 0)
    if hasattr(M, "as_samples"):
        kind, text = message(M.as_samples, [[1.0, np.nan]])
        assert (kind, text) == message(C.check_finite_array, "X", [[1.0, np.nan]])
    assert M.positive_int(3, "n") == 3
