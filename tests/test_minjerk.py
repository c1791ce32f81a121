"""Tests for seqbook.tasks.minjerk."""

from math import factorial

import numpy as np
import pytest

from seqbook.tasks.minjerk import MinJerkSpline, minjerk, minjerk_profile, minjerk_via


def test_profile_endpoints_and_symmetry():
    tau = np.linspace(0.0, 1.0, 101)
    s, ds, dds = minjerk_profile(tau)
    np.testing.assert_allclose([s[0], s[-1]], [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose([ds[0], ds[-1], dds[0], dds[-1]], 0.0, atol=1e-12)
    # s(1 − τ) = 1 − s(τ): velocity symmetric, acceleration antisymmetric
    np.testing.assert_allclose(s[::-1], 1.0 - s, atol=1e-14)
    np.testing.assert_allclose(ds[::-1], ds, atol=1e-12)
    np.testing.assert_allclose(dds[::-1], -dds, atol=1e-12)
    # peak velocity 15/8 at mid-time, monotone path
    assert ds[50] == pytest.approx(1.875, abs=1e-12)
    assert np.all(np.diff(s) > 0)


def test_profile_derivatives_are_analytic():
    tau = np.linspace(0.05, 0.95, 19)
    h = 1e-6
    s, ds, dds = minjerk_profile(tau)
    sp, dsp, _ = minjerk_profile(tau + h)
    sm, dsm, _ = minjerk_profile(tau - h)
    np.testing.assert_allclose(ds, (sp - sm) / (2 * h), atol=1e-8)
    np.testing.assert_allclose(dds, (dsp - dsm) / (2 * h), atol=1e-7)


def test_point_to_point():
    x0, x1 = np.array([0.0, 1.0, -2.0]), np.array([1.0, 1.0, 3.0])
    t, x, xd, xdd = minjerk(x0, x1, n=51, duration=2.0)
    assert t.shape == (51,) and x.shape == (51, 3)
    np.testing.assert_allclose(x[0], x0)
    np.testing.assert_allclose(x[-1], x1)
    np.testing.assert_allclose(xd[[0, -1]], 0.0, atol=1e-14)
    np.testing.assert_allclose(xdd[[0, -1]], 0.0, atol=1e-14)
    np.testing.assert_allclose(x[25], (x0 + x1) / 2, atol=1e-14)
    np.testing.assert_allclose(xd[25], 1.875 * (x1 - x0) / 2.0, atol=1e-12)


def test_via_spline_two_points_equals_quintic():
    a = minjerk([0.0, 2.0], [1.0, -1.0], n=33, duration=1.5)
    b = minjerk_via([[0.0, 2.0], [1.0, -1.0]], n=33, duration=1.5)
    for u, v in zip(a, b):
        np.testing.assert_allclose(u, v, atol=1e-10)


def test_via_spline_passes_points_and_is_smooth():
    rng = np.random.default_rng(0)
    P = rng.normal(size=(5, 4, 2))  # trailing batch shape carried along
    times = np.array([0.0, 0.3, 1.0, 1.2, 2.0])
    spl = MinJerkSpline(P, times=times)
    x, xd, xdd = spl(times)
    np.testing.assert_allclose(x, P, atol=1e-10)
    np.testing.assert_allclose(xd[[0, -1]], 0.0, atol=1e-10)
    np.testing.assert_allclose(xdd[[0, -1]], 0.0, atol=1e-9)
    # derivatives 1..4 continuous at each interior via-point (left piece at its end, right
    # piece at its start); the fifth derivative may jump
    h = np.diff(times)
    for i in range(len(times) - 2):
        for r in (1, 2, 3, 4):
            left = sum(
                factorial(j) / factorial(j - r) * h[i] ** (j - r) * spl.coef[i, j]
                for j in range(r, 6)
            )
            right = factorial(r) * spl.coef[i + 1, r]
            np.testing.assert_allclose(left, right, rtol=1e-8, atol=1e-8)
    # derivatives agree with finite differences
    t = np.linspace(0.05, 1.95, 40)
    h = 1e-6
    np.testing.assert_allclose(spl(t)[1], (spl(t + h)[0] - spl(t - h)[0]) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(spl(t)[2], (spl(t + h)[1] - spl(t - h)[1]) / (2 * h), atol=1e-5)


def test_via_spline_minimises_jerk():
    # adding a perturbation that keeps the via-points and the rest conditions raises the cost
    P = np.array([[0.0], [1.0], [0.2], [0.5]])
    spl = MinJerkSpline(P, duration=3.0)
    t = np.linspace(0.0, 3.0, 30001)

    def cost(extra):
        x = spl(t)[0][:, 0] + extra
        jerk = np.gradient(np.gradient(np.gradient(x, t), t), t)
        return np.trapezoid(jerk[50:-50] ** 2, t[50:-50])

    bump = np.sin(np.pi * t) ** 4 * np.sin(2 * np.pi * t / 3.0) * 0.02  # zero at t = 0, 1, 2, 3
    assert cost(0.0) < cost(bump)
    assert cost(0.0) < cost(-bump)


def test_bad_input():
    with pytest.raises(ValueError, match="tau"):
        minjerk_profile([1.2])
    with pytest.raises(ValueError, match="n"):
        minjerk(0.0, 1.0, n=1)
    with pytest.raises(ValueError, match="shape"):
        minjerk([0.0, 1.0], [1.0], n=5)
    with pytest.raises(ValueError, match="NaN"):
        minjerk_via([[0.0], [np.nan]], n=5)
    with pytest.raises(ValueError, match="increasing"):
        MinJerkSpline([0.0, 1.0, 2.0], times=[0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="duration"):
        minjerk(0.0, 1.0, n=3, duration=-1.0)
    with pytest.raises(ValueError, match="t must"):
        MinJerkSpline([0.0, 1.0])([2.0])
