"""seqbook.dynamics on the closed loops of real seqbook.nn models (CTRNN, MTRNN)."""

import numpy as np
import pytest

import seqbook.dynamics as D

nn = pytest.importorskip("seqbook.nn.ctrnn")
from seqbook.nn.ctrnn import CTRNN  # noqa: E402
from seqbook.nn.mtrnn import MTRNN  # noqa: E402


def _agree(cl, subnet, steps=4000, transient=500):
    rng = np.random.default_rng(0)
    x0 = cl.sample_state(6, rng)
    mle = D.network_mle(cl, subnet, steps=steps, transient=transient, x0=x0, rng=rng)
    spec = D.lyapunov_spectrum(
        cl.step, cl.jacobian, x0, steps=steps, transient=transient, n_exponents=2, rng=rng
    )
    return mle, spec


@pytest.mark.parametrize("weight_scale", [0.5, 3.0])
def test_network_mle_on_ctrnn_matches_qr_spectrum(weight_scale):
    model = CTRNN(3, 12, 3, tau=4.0, weight_scale=weight_scale, rng=np.random.default_rng(1))
    cl = model.closed_loop_map()
    assert cl.n == 12
    np.testing.assert_allclose(
        cl.jacobian(cl.sample_state(2, np.random.default_rng(2))),
        D.numerical_jacobian(cl.step, cl.sample_state(2, np.random.default_rng(2))),
        atol=1e-6,
    )
    mle, spec = _agree(cl, "all")
    assert mle.exponents.shape == (6,) and np.all(np.isfinite(mle.exponents))
    # the renormalised two-trajectory estimate and the QR estimate of the largest exponent agree
    assert abs(mle.mean - spec[:, 0].mean()) < 0.02 + 0.1 * abs(spec[:, 0].mean())


def test_network_mle_on_mtrnn_slow_and_fast():
    model = MTRNN(
        [("out", 4, "softmax")],
        n_fast=8,
        n_slow=6,
        tau_slow=20.0,
        weight_scale=2.0,
        rng=np.random.default_rng(3),
    )
    cl = model.closed_loop_map()
    assert {"slow", "fast", "io"} <= set(cl.groups)
    x0 = cl.sample_state(4, np.random.default_rng(4))
    res = {}
    for method in ("projection", "conditional"):
        for sub in ("slow", "fast"):
            r = D.network_mle(
                cl,
                sub,
                method=method,
                steps=3000,
                transient=300,
                x0=x0,
                rng=np.random.default_rng(5),
            )
            assert r.exponents.shape == (4,) and np.all(np.isfinite(r.exponents))
            res[method, sub] = r.mean
    spec = D.lyapunov_spectrum(cl.step, cl.jacobian, x0, steps=3000, transient=300, n_exponents=1)
    # a part of the separation cannot grow faster than the whole: projection <= global (+ noise)
    assert res["projection", "slow"] <= spec.mean() + 0.02
    assert res["projection", "fast"] <= spec.mean() + 0.02


def test_closed_loop_fixed_points_of_a_contracting_ctrnn():
    model = CTRNN(3, 10, 3, tau=3.0, weight_scale=0.3, rng=np.random.default_rng(6))
    cl = model.closed_loop_map()
    fp = D.closed_loop_fixed_points(cl, n_starts=16, rng=np.random.default_rng(7))
    # small weights: one globally attracting fixed point, reached from every start
    assert len(fp) == 1 and fp.stable.all()
    np.testing.assert_allclose(cl.step(fp.x), fp.x, atol=1e-9)
    # its largest multiplier is the exponent of the orbits that converge to it
    mle = D.network_mle(cl, "all", steps=21000, transient=1000, n_samples=3, renorm_every=5)
    np.testing.assert_allclose(mle.exponents, np.log(np.abs(fp.eigenvalues[0, 0])), atol=1e-3)


def test_mtrnn_conditional_and_projection_exponents_at_a_stable_fixed_point():
    """Known answers for both readings on a real MTRNN: near a stable fixed point x*, a separation
    of the whole network grows at ln ρ(J) (projection, on any part that sees the leading mode);
    a separation confined to one part, the rest held on the reference, at ln ρ(J_SS)."""
    model = MTRNN(
        [("out", 4, "softmax")],
        n_fast=8,
        n_slow=6,
        tau_slow=20.0,
        weight_scale=0.4,
        rng=np.random.default_rng(3),
    )
    cl = model.closed_loop_map()
    fp = D.closed_loop_fixed_points(cl, n_starts=8, rng=np.random.default_rng(4))
    assert len(fp) == 1 and fp.stable.all()
    J = cl.jacobian(fp.x)[0]
    x0 = fp.x + 1e-3 * np.random.default_rng(5).standard_normal((3, cl.n))
    kw = dict(steps=6000, transient=500, x0=x0, renorm_every=5, rng=np.random.default_rng(6))
    whole = np.log(np.max(np.abs(np.linalg.eigvals(J))))
    for part in ("slow", "fast"):
        S = cl.groups[part]
        own = np.log(np.max(np.abs(np.linalg.eigvals(J[np.ix_(S, S)]))))
        cond = D.network_mle(cl, part, method="conditional", **kw)
        proj = D.network_mle(cl, part, method="projection", **kw)
        np.testing.assert_allclose(cond.exponents, own, atol=2e-3)
        np.testing.assert_allclose(proj.exponents, whole, atol=2e-3)
    # the two readings differ here: the parts are coupled both ways
    S = cl.groups["fast"]
    assert abs(np.log(np.max(np.abs(np.linalg.eigvals(J[np.ix_(S, S)])))) - whole) > 0.01
