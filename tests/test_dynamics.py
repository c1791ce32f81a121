"""Known answers for seqbook.dynamics: fixed points, bifurcations, Lyapunov exponents, symbols."""

import math

import numpy as np
import pytest

import seqbook.dynamics as D
from seqbook.dynamics import systems as S
from seqbook.nn.closed_loop import ClosedLoop


def rng(seed=0):
    return np.random.default_rng(seed)


# --------------------------------------------------------------------------- Lyapunov exponents
def test_logistic_r4_is_ln2():
    cl = S.logistic(4.0)
    x0 = rng(1).uniform(0.1, 0.9, size=(16, 1))
    lam = D.max_lyapunov(cl.step, x0, steps=20000, transient=100, n_separations=2, rng=rng(2))
    assert lam.shape == (16, 2)
    assert lam.mean() == pytest.approx(math.log(2), rel=0.01)
    lam_d = D.lyapunov_from_derivative(
        lambda x: 4 * x * (1 - x), lambda x: 4 * (1 - 2 * x), x0[:, 0], steps=20000, transient=100
    )
    assert lam_d.mean() == pytest.approx(math.log(2), rel=0.01)


def test_logistic_batched_over_r_matches_derivative_average():
    r = np.array([2.8, 3.2, 3.7, 3.9])
    cl = S.logistic(r)
    x0 = np.full((4, 1), 0.3)
    lam = D.max_lyapunov(cl.step, x0, steps=30000, transient=1000, n_separations=3)
    ref = D.lyapunov_from_derivative(
        lambda x: r * x * (1 - x), lambda x: r * (1 - 2 * x), x0[:, 0], steps=30000, transient=1000
    )
    assert lam[0].mean() == pytest.approx(math.log(0.8), abs=1e-3)  # stable x* = 1 - 1/r
    np.testing.assert_allclose(lam.mean(axis=1), ref, atol=0.02)


def test_stable_fixed_point_exponent_is_log_derivative():
    # x <- tanh(w x) + c with |w| < 1: one stable fixed point, lambda = ln |f'(x*)|
    w, c = 0.6, 0.3
    fp = D.find_fixed_points(lambda x: np.tanh(w * x) + c, [[0.0]])
    x_star = fp.x[0, 0]
    expected = math.log(w * (1 - math.tanh(w * x_star) ** 2))
    lam = D.max_lyapunov(
        lambda x: np.tanh(w * x) + c, [[1.0], [-1.0]], steps=2000, transient=200, renorm_every=5
    )
    np.testing.assert_allclose(lam, expected, atol=1e-6)
    assert fp.labels == ["stable node"]


def test_contracting_linear_map_exact_exponents():
    # A = Q diag(0.9, 0.5, 0.2) Q^T: exponents ln 0.9, ln 0.5, ln 0.2; sum ln |det A|
    Q, _ = np.linalg.qr(rng(3).standard_normal((3, 3)))
    A = Q @ np.diag([0.9, 0.5, 0.2]) @ Q.T
    step = lambda x: x @ A.T  # noqa: E731
    jac = lambda x: np.broadcast_to(A, (x.shape[0], 3, 3))  # noqa: E731
    x0 = rng(4).standard_normal((5, 3))
    spec = D.lyapunov_spectrum(step, jac, x0, steps=400, rng=rng(5))
    np.testing.assert_allclose(spec, np.log([0.9, 0.5, 0.2])[None].repeat(5, 0), atol=0.01)
    np.testing.assert_allclose(spec.sum(axis=1), math.log(abs(np.linalg.det(A))), atol=1e-9)
    lam = D.max_lyapunov(step, x0, steps=400, renorm_every=2)
    np.testing.assert_allclose(lam, math.log(0.9), atol=0.01)


def test_periodic_orbit_of_a_flow_has_zero_exponent():
    # Stuart-Landau oscillator (Hopf normal form), a stable limit cycle of radius 1
    dt = 0.01

    def step(x):
        r2 = np.sum(x**2, axis=1, keepdims=True)
        rot = np.column_stack([-x[:, 1], x[:, 0]])
        return x + dt * ((1 - r2) * x + 2.0 * rot)

    lam = D.max_lyapunov(step, [[0.5, 0.0], [0.0, 1.5]], steps=30000, transient=2000, dt=dt)
    np.testing.assert_allclose(lam, 0.0, atol=0.01)


def test_chaotic_ctrnn_spectrum_and_mle_agree():
    dt = 0.02
    cl = S.chaotic_ctrnn(dt=dt)
    x0 = rng(6).standard_normal((4, 4))
    spec = D.lyapunov_spectrum(
        cl.step, cl.jacobian, x0, steps=40000, transient=2000, dt=dt, reorth_every=5
    )
    mle = D.max_lyapunov(cl.step, x0, steps=40000, transient=2000, dt=dt)
    assert np.all(spec[:, 0] > 0.1)
    np.testing.assert_allclose(spec[:, 1], 0.0, atol=0.02)  # the flow direction
    assert np.all(spec.sum(axis=1) < 0)  # dissipative
    assert abs(mle.mean() - spec[:, 0].mean()) < 0.03


def test_jacobian_of_leaky_network_matches_finite_difference():
    cl = S.slow_fast_network(8, 6, rng=rng(7))
    x = rng(8).uniform(-1, 1, (3, 14))
    np.testing.assert_allclose(cl.jacobian(x), D.numerical_jacobian(cl.step, x), atol=1e-8)


def test_network_mle_two_readings():
    cl = S.slow_fast_network(8, 8, tau_slow=10.0, rng=rng(9))
    kw = dict(steps=6000, transient=1000, n_samples=6, rng=rng(10))
    proj_slow = D.network_mle(cl, "slow", method="projection", **kw)
    proj_fast = D.network_mle(
        cl, "fast", method="projection", rng=rng(10), steps=6000, transient=1000, n_samples=6
    )
    cond_slow = D.network_mle(cl, "slow", method="conditional", **{**kw, "rng": rng(10)})
    cond_fast = D.network_mle(cl, "fast", method="conditional", **{**kw, "rng": rng(10)})
    assert proj_slow.exponents.shape == (6,)
    # two-way coupling: the projection reading gives the global exponent for both parts
    assert proj_slow.mean > 0.005 and proj_fast.mean > 0.005
    assert abs(proj_slow.mean - proj_fast.mean) < 0.1 * proj_slow.mean
    # conditional reading: chaotic slow part, entrained (contracting) fast part
    assert cond_slow.fraction_positive == 1.0
    assert cond_fast.fraction_positive == 0.0 and cond_fast.mean < -0.1
    # "all" in either reading is the ordinary MLE
    full = D.network_mle(cl, "all", **{**kw, "rng": rng(10)})
    np.testing.assert_allclose(full.mean, proj_slow.mean, rtol=0.1)


def test_network_mle_accepts_a_model_with_closed_loop_map():
    class Toy:
        def closed_loop_map(self):
            return S.logistic(4.0)

    res = D.network_mle(Toy(), "all", steps=5000, n_samples=8, transient=10, record=True)
    assert res.mean == pytest.approx(math.log(2), rel=0.05)
    assert res.history.shape == (499, 8)  # ceil(4990 / 10) renormalisations
    assert 0.0 <= res.fraction_positive <= 1.0 and res.fraction_positive == 1.0


# ------------------------------------------------------------------ fixed points, bifurcations
def test_pitchfork_of_tanh_map_at_w1():
    br = D.continue_natural(lambda x, w: np.tanh(w * x), [0.0], np.linspace(0.5, 1.5, 11))
    assert len(br.bifurcations) == 1
    b = br.bifurcations[0]
    assert b.type == "branch point" and b.p == pytest.approx(1.0, abs=1e-8)
    assert br.stable[br.p < 1].all() and not br.stable[br.p > 1].any()
    # past w = 1 two new stable fixed points +-x*, found by Newton from +-1
    fp = D.closed_loop_fixed_points(S.tanh_map(1.5), x0=[[-1.0], [0.0], [1.0]])
    assert len(fp) == 3
    assert fp.labels == ["stable node", "unstable node", "stable node"]
    assert fp.x[2, 0] == pytest.approx(np.tanh(1.5 * fp.x[2, 0]), abs=1e-10)


def test_logistic_period_doubling_points():
    f = lambda x, r: r * x * (1 - x)  # noqa: E731
    br1 = D.continue_natural(f, [0.6], np.linspace(2.5, 3.3, 9))
    assert [b.type for b in br1.bifurcations] == ["period doubling"]
    assert br1.bifurcations[0].p == pytest.approx(3.0, abs=1e-8)
    x = 0.5
    for _ in range(2000):
        x = 3.2 * x * (1 - x)
    br2 = D.continue_natural(D.iterate(f, 2), [x], np.linspace(3.2, 3.5, 7))
    assert br2.bifurcations[0].type == "period doubling"
    assert br2.bifurcations[0].p == pytest.approx(1 + math.sqrt(6), abs=1e-7)


def test_self_connected_neuron_folds_and_bistability():
    w, theta = 6.0, -3.0
    folds = S.neuron_fold_points(w, theta)
    F = lambda u, I: S.neuron_field(u, w, theta, I)  # noqa: E731
    arc = D.continue_arclength(F, [-5.0], -2.0, p_range=(-2, 2), ds=0.05, kind="flow")
    found = sorted(b.p for b in arc.bifurcations if b.type == "fold")
    np.testing.assert_allclose(found, folds[:, 0], atol=1e-4)
    nat = D.continue_natural(F, [-5.0], np.linspace(-2, 2, 41), kind="flow")
    assert nat.bifurcations[0].type == "fold"
    assert nat.bifurcations[0].p == pytest.approx(folds[1, 0], abs=1e-5)
    fp = D.find_fixed_points(lambda u: F(u, 0.0), np.linspace(-8, 8, 17)[:, None], kind="flow")
    assert fp.labels == ["stable node", "unstable node", "stable node"]
    assert fp.x[1, 0] == pytest.approx(3.0, abs=1e-9)  # symmetric point u = -theta


def test_classify_two_dimensional_types():
    ev = np.array([[0.5 + 0.5j, 0.5 - 0.5j], [2.0, 0.3], [1.5, 1.2], [1.0, 0.5]])
    assert D.classify(ev, "map") == ["stable focus", "saddle", "unstable node", "non-hyperbolic"]
    assert D.classify(np.array([[-1 + 2j, -1 - 2j], [1.0, -1.0]]), "flow") == [
        "stable focus",
        "saddle",
    ]


def test_orbit_diagram_period_two_and_batched():
    r = np.array([2.8, 3.2, 3.5, 4.0])
    orb = D.orbit_diagram(lambda x, r: r * x * (1 - x), r, [0.2, 0.7], transient=2000, n_keep=64)
    assert orb.shape == (64, 4, 2)
    n_distinct = [np.unique(orb[:, i, 0].round(6)).size for i in range(4)]
    assert n_distinct[:3] == [1, 2, 4] and n_distinct[3] > 30


# ------------------------------------------------------------------------- symbolic dynamics
def test_markov_chain_transition_matrix_and_entropy_rate():
    P = np.array([[0.9, 0.1, 0.0], [0.2, 0.5, 0.3], [0.4, 0.0, 0.6]])
    s = D.sample_markov_chain(P, 20000, n_chains=5, rng=rng(11))
    assert s.shape == (5, 20000)
    np.testing.assert_allclose(D.transition_matrix(s, 3), P, atol=0.01)
    h = D.markov_entropy_rate(P)
    pi = D.stationary_distribution(P)
    np.testing.assert_allclose(pi @ P, pi, atol=1e-12)
    assert D.entropy_rate(s, L=3) == pytest.approx(h, abs=0.01)
    assert D.block_entropy(s, 1) == pytest.approx(-(pi * np.log(pi)).sum(), abs=0.01)


def test_logistic_r4_symbolic_entropy_is_ln2():
    x = D.orbit_diagram(lambda x, r: r * x * (1 - x), [4.0], [0.1234], transient=10, n_keep=50000)
    s = D.symbolize(x[:, 0, 0], edges=[0.5])
    assert D.entropy_rate(s, L=5) == pytest.approx(math.log(2), abs=0.01)
    np.testing.assert_allclose(D.transition_matrix(s), 0.5, atol=0.02)


def test_symbolize_centers_and_collapse():
    s = D.symbolize([[0.1, 0.0], [0.9, 1.1], [0.2, -0.1]], centers=[[0, 0], [1, 1]])
    assert s.tolist() == [0, 1, 0]
    assert D.collapse_repeats([0, 0, 1, 1, 1, 0, 2, 2]).tolist() == [0, 1, 0, 2]
    P = D.transition_matrix([0, 1, 0, 1], n_symbols=3)
    assert np.isnan(P[2]).all() and P[0, 1] == 1.0


# ----------------------------------------------------------------------------------- bad input
def test_bad_input_raises_value_error():
    cl = S.logistic(4.0)
    with pytest.raises(ValueError, match="x0 must be finite"):
        D.max_lyapunov(cl.step, [[np.nan]], steps=100)
    with pytest.raises(ValueError, match="subnet indices"):
        D.network_mle(S.slow_fast_network(4, 3), [0, 7], steps=100, n_samples=2)
    with pytest.raises(ValueError, match="unknown subnetwork"):
        D.network_mle(S.slow_fast_network(4, 3), "middle", steps=100, n_samples=2)
    with pytest.raises(ValueError, match="must exceed transient"):
        D.max_lyapunov(cl.step, [[0.3]], steps=100, transient=100)
    with pytest.raises(ValueError, match="must exceed transient"):
        D.lyapunov_spectrum(cl.step, cl.jacobian, [[0.3]], steps=50, transient=60)
    with pytest.raises(ValueError, match="method must be"):
        D.network_mle(cl, "all", method="global", steps=100, n_samples=2)
    with pytest.raises(ValueError, match="non-finite"), np.errstate(all="ignore"):
        D.max_lyapunov(lambda x: x**2 + 2.0, [[1.0]], steps=2000)
    with pytest.raises(ValueError, match="kind must be"):
        D.newton(lambda x: x, [[0.0]], kind="ode")
    with pytest.raises(TypeError, match="ClosedLoop"):
        D.network_mle(object(), "all", steps=100)
    with pytest.raises(TypeError, match="steps must be an integer"):
        D.max_lyapunov(cl.step, [[0.3]], steps=1e4)
    with pytest.raises(ValueError, match="r must hold"):
        S.logistic(5.0)
    with pytest.raises(TypeError, match="symbols must be integers"):
        D.transition_matrix([0.5, 1.0])


def test_closed_loop_contract_used_as_is():
    A = np.diag([0.5, -0.25])
    cl = ClosedLoop(step=lambda x: x @ A.T, n=2, groups={"a": [0], "b": [1]})
    res = D.network_mle(cl, "b", method="conditional", steps=200, n_samples=3, renorm_every=2)
    np.testing.assert_allclose(res.exponents, math.log(0.25), atol=1e-9)
    fp = D.closed_loop_fixed_points(cl, n_starts=4)
    assert len(fp) == 1 and np.allclose(fp.x, 0) and fp.stable.all()


# ---------------------------------------------------- known answer for the two subnetwork readings
#: the maximum Lyapunov exponent of the Hénon map at a = 1.4, b = 0.3 (Sprott 2003, Table A.1)
HENON_MLE = 0.41922


def henon_driving_linear(rate: float = 0.5) -> ClosedLoop:
    """A Hénon map (x, y) driving a contracting linear part z' = rate R z + (x, x) (R a rotation).

    Nothing feeds back into the Hénon part, so its exponent is the Hénon map's own (0.41922);
    a perturbation confined to z shrinks by exactly ``rate`` per step (|rate R| = rate).
    """
    th = 0.7
    A = rate * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]])

    def step(s):
        x, y, z = s[:, 0], s[:, 1], s[:, 2:]
        out = np.empty_like(s)
        out[:, 0] = 1.0 - 1.4 * x**2 + y
        out[:, 1] = 0.3 * x
        out[:, 2:] = z @ A.T + x[:, None]
        return out

    def sample(n, r):
        s = np.zeros((n, 4))
        s[:, :2] = 0.1 + 0.01 * r.standard_normal((n, 2))
        return s

    return ClosedLoop(
        step=step, n=4, groups={"driver": [0, 1], "driven": [2, 3]}, sample_state=sample
    )


def test_subnetwork_readings_known_answer_henon_driving_a_contraction():
    cl = henon_driving_linear(0.5)
    kw = dict(steps=60_000, transient=1000, n_samples=6, renorm_every=5)
    res = {
        (m, p): D.network_mle(cl, p, method=m, rng=rng(30), **kw).mean
        for m in ("projection", "conditional")
        for p in ("driver", "driven")
    }
    # the driver's exponent is the Hénon map's in both readings (nothing feeds back into it)
    assert res["projection", "driver"] == pytest.approx(HENON_MLE, abs=0.01)
    assert res["conditional", "driver"] == pytest.approx(HENON_MLE, abs=0.01)
    # conditional: the driven part contracts at its own rate, ln 0.5, whatever drives it
    assert res["conditional", "driven"] == pytest.approx(math.log(0.5), abs=1e-6)
    # projection: the driver's perturbation leaks into the driven part, which then grows at the
    # driver's rate -- the projection reading cannot tell the two parts apart
    assert res["projection", "driven"] == pytest.approx(HENON_MLE, abs=0.01)
    # and a faster contraction is seen only by the conditional reading
    fast = henon_driving_linear(0.2)
    cond = D.network_mle(fast, "driven", method="conditional", rng=rng(30), **kw).mean
    proj = D.network_mle(fast, "driven", method="projection", rng=rng(30), **kw).mean
    assert cond == pytest.approx(math.log(0.2), abs=1e-6)
    assert proj == pytest.approx(HENON_MLE, abs=0.01)


# ------------------------------------------------------------- every tool accepts a ClosedLoop
def test_max_lyapunov_spectrum_and_newton_accept_a_closed_loop():
    cl = S.chaotic_ctrnn(dt=0.05)
    x0 = rng(40).standard_normal((2, 4))
    kw = dict(steps=3000, transient=500, dt=0.05)
    a = D.max_lyapunov(cl, x0, rng=rng(41), **kw)
    b = D.max_lyapunov(cl.step, x0, rng=rng(41), **kw)
    np.testing.assert_array_equal(a, b)
    s1 = D.lyapunov_spectrum(cl, x0, rng=rng(42), **kw)
    s2 = D.lyapunov_spectrum(cl.step, cl.jacobian, x0, rng=rng(42), **kw)
    np.testing.assert_array_equal(s1, s2)

    class Model:
        def closed_loop_map(self):
            return cl

    np.testing.assert_array_equal(D.max_lyapunov(Model(), x0, rng=rng(41), **kw), b)
    A = np.diag([0.5, -0.25])
    lin = ClosedLoop(
        step=lambda x: x @ A.T + 1.0, n=2, jacobian=lambda x: np.tile(A, (len(x), 1, 1))
    )
    x, ok, _ = D.newton(lin, [[3.0, 3.0]])
    assert ok.all() and np.allclose(lin.step(x), x)
    assert len(D.find_fixed_points(lin, [[0.0, 0.0], [5.0, 5.0]])) == 1


def test_lyapunov_doors_refuse_bad_input():
    cl = S.logistic(4.0)
    for bad in (0, 0.0, -0.1, float("inf"), float("nan")):
        with pytest.raises(ValueError, match="dt must be a finite number > 0"):
            D.lyapunov_spectrum(cl.step, cl.jacobian, [[0.3]], steps=100, dt=bad)
        with pytest.raises(ValueError, match="dt must be a finite number > 0"):
            D.max_lyapunov(cl.step, [[0.3]], steps=100, dt=bad)
        with pytest.raises(ValueError, match="dt must be a finite number > 0"):
            D.network_mle(cl, "all", steps=100, n_samples=2, dt=bad)
    with pytest.raises(TypeError, match="dt must be a real number"):
        D.max_lyapunov(cl.step, [[0.3]], steps=100, dt="1")
    with pytest.raises(ValueError, match="d0 must be a finite number > 0"):
        D.max_lyapunov(cl.step, [[0.3]], steps=100, d0=0.0)
    with pytest.raises(TypeError, match="step must be a function"):
        D.max_lyapunov(3, [[0.3]], steps=100)
    with pytest.raises(TypeError, match="rng must be a numpy.random.Generator"):
        D.max_lyapunov(cl.step, [[0.3]], steps=100, rng=0)
    no_jac = ClosedLoop(step=cl.step, n=1)
    with pytest.raises(TypeError, match="jacobian must be a function"):
        D.lyapunov_spectrum(no_jac, [[0.3]], steps=100)
