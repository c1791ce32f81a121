import math

import numpy as np
import pytest

from seqbook.experiments import logistic_lyapunov as exp


def test_known_exponents():
    r = np.array([2.8, 3.2, 4.0])
    lam = exp.lyapunov_logistic(r, 20000, 500, np.array([0.3, 0.7])).mean(axis=1)
    # stable fixed point x* = 1 - 1/r: lambda = ln|2 - r|
    assert lam[0] == pytest.approx(math.log(abs(2 - 2.8)), abs=1e-3)
    assert lam[1] < 0  # period 2
    assert lam[2] == pytest.approx(math.log(2), rel=0.01)


def test_run_quick_claims_hold():
    res = exp.run("quick", seed=1, progress=False)
    assert res.arrays["r"].shape == res.arrays["lyapunov"].shape
    assert res.all_hold, res.claims


@pytest.mark.parametrize("r", [np.array([0.0]), np.array([4.5]), np.array([np.nan])])
def test_bad_r(r):
    with pytest.raises(ValueError, match="r must be"):
        exp.lyapunov_logistic(r, 10, 0, np.array([0.5]))


def test_run_returns_exactly_the_declared_metrics_and_claims():
    from seqbook.experiments import check_declared

    res = exp.run("quick", seed=0, progress=False)
    check_declared(exp, res)
    assert res.claim("ln2_at_r4")["source"].startswith("known result")


def test_progress_bar_goes_to_stderr_only_when_asked(capsys):
    from seqbook.experiments import logistic_lyapunov

    logistic_lyapunov.run("quick", progress=False)
    assert capsys.readouterr().err == ""
    logistic_lyapunov.run("quick", progress=True)
    assert "logistic_lyapunov" in capsys.readouterr().err
