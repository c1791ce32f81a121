"""Lyapunov exponents: the renormalised two-trajectory estimate, the QR spectrum, subnetworks.

The maximum Lyapunov exponent (MLE) of a map ``x_{t+1} = F(x_t)`` is the mean exponential rate
at which a small separation grows (Tani 2014, appendix)::

    lambda = lim_{t -> inf} (1/t) ln(|dX_t| / |dX_0|).

:func:`max_lyapunov` estimates it as Benettin et al. (1980) do: follow a reference orbit and a
perturbed copy a distance ``d0`` away, and every ``renorm_every`` steps add the log of the growth
of their distance and pull the copy back to distance ``d0`` along the current separation. The
reference orbits and all perturbed copies are stacked into one batch, so one call of ``step``
advances everything (one matmul per time step for a network).

:func:`lyapunov_spectrum` follows ``k`` tangent vectors with the Jacobian and re-orthonormalises
them by QR (a batched ``np.linalg.qr`` on a stack of matrices); the exponents are the mean logs
of the diagonal of ``R``.

:func:`network_mle` gives the MLE of a *subnetwork* of a closed-loop network in two readings of
Tani (2014, appendix):

``"projection"``
    perturb and evolve the whole network; measure the separation on the subnetwork's components
    only. With two-way coupling, every part ends up growing at the global rate.
``"conditional"``
    perturb only the subnetwork and drive its perturbed copy by the reference trajectory of the
    rest of the network (a conditional Lyapunov exponent, Pecora & Carroll 1990). This tells a
    chaotic part from a part that is entrained by it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from seqbook._checks import check_generator
from seqbook.dynamics._checks import (
    as_index,
    as_map,
    as_states,
    check_finite_step,
    index_or_slice,
    positive_float,
    positive_int,
)

METHODS = ("projection", "conditional")


def _check_steps(steps, transient, renorm_every: int = 1) -> tuple[int, int]:
    steps = positive_int(steps, "steps")
    transient = positive_int(transient, "transient", minimum=0)
    if steps - transient < renorm_every:
        raise ValueError(
            f"steps ({steps}) must exceed transient ({transient}) by at least "
            f"{renorm_every} measured step(s); got {steps - transient} step(s) left to measure"
        )
    return steps, transient


def renormalised_growth(
    step: Callable[[np.ndarray], np.ndarray],
    x0: np.ndarray,
    *,
    steps: int,
    transient: int,
    d0: float,
    renorm_every: int,
    n_separations: int,
    rng: np.random.Generator,
    subnet: np.ndarray,
    conditional: bool,
    record: bool,
) -> tuple[np.ndarray, np.ndarray | None]:
    """The renormalised two-trajectory estimate itself (Benettin et al. 1980), for both readings.

    ``max_lyapunov`` and ``network_mle`` check their arguments and call this. It follows ``B``
    reference orbits and ``n_separations`` perturbed copies of each, stacked into one batch so
    that one call of ``step`` advances them all; every ``renorm_every`` steps it adds
    ``ln(|dX| / |dX_prev|)`` on the measured components ``subnet`` and pulls each copy back to
    distance ``d0``. With ``conditional=True`` the copies differ from the reference only on
    ``subnet``: after every step the rest of each copy is overwritten with the reference's.

    Returns
    -------
    exponents : ndarray, shape (B, n_separations)
        Per step (divide by ``dt`` for a flow).
    history : ndarray, shape (n_renorm, n_separations, B), or None
        Running estimates after every renormalisation (``record=True``).
    """
    B, n = x0.shape
    m = n_separations
    x = x0.copy()
    for _ in range(transient):
        x = step(x)
    check_finite_step(x, transient, "reference trajectory (transient)")
    S = index_or_slice(subnet)
    rest = np.setdiff1d(np.arange(n), subnet)
    R = index_or_slice(rest) if rest.size else None

    # initial separations: random directions of length d0 (on the subnet only when conditional)
    d = rng.standard_normal((m, B, n))
    if conditional and R is not None:
        d[:, :, R] = 0.0
    d *= d0 / np.linalg.norm(d, axis=-1, keepdims=True)
    X = np.empty((1 + m, B, n))
    X[0] = x
    X[1:] = x + d
    flat = X.reshape((1 + m) * B, n)
    # |dX| on the measured components, right after the last renormalisation
    prev = np.linalg.norm(d[:, :, S], axis=-1)
    log_sum = np.zeros((m, B))
    n_measure = steps - transient
    hist = [] if record else None
    for t in range(1, n_measure + 1):
        flat = step(flat)
        if conditional and R is not None:
            # the perturbed copies see the reference trajectory of the rest of the network
            X3 = flat.reshape(1 + m, B, n)
            X3[1:, :, R] = X3[0][:, R]
            flat = X3.reshape((1 + m) * B, n)
        if t % renorm_every == 0 or t == n_measure:
            X3 = flat.reshape(1 + m, B, n)
            check_finite_step(X3, transient + t)
            D = X3[1:] - X3[0]
            now = np.linalg.norm(D[:, :, S], axis=-1)
            if np.any(now == 0.0):
                raise ValueError(
                    f"a separation collapsed to zero at step {transient + t} (below the "
                    f"floating-point resolution of states up to |x| = {np.abs(X3).max():.3g}): "
                    f"use a smaller renorm_every (got {renorm_every}) or a larger d0"
                )
            # Tani 2014, appendix: lambda = lim (1/t) ln(|dX_t| / |dX_0|), summed piecewise
            log_sum += np.log(now / prev)
            full = now if conditional else np.linalg.norm(D, axis=-1)
            scale = d0 / full
            D *= scale[..., None]
            X3[1:] = X3[0] + D
            flat = X3.reshape((1 + m) * B, n)
            prev = now * scale
            if record:
                hist.append(log_sum / t)
    history = np.stack(hist) if record else None
    return log_sum.T / n_measure, history


def max_lyapunov(
    step: Callable[[np.ndarray], np.ndarray],
    x0,
    *,
    steps: int,
    transient: int = 0,
    d0: float = 1e-8,
    renorm_every: int = 10,
    n_separations: int = 1,
    dt: float = 1.0,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """Maximum Lyapunov exponent by the renormalised two-trajectory method (Benettin et al. 1980).

    Parameters
    ----------
    step : callable, ClosedLoop or model
        The map: ``step(x)`` with ``x`` of shape ``(M, n)`` returns shape ``(M, n)``; a
        :class:`seqbook.nn.closed_loop.ClosedLoop` (or a model, through its
        ``closed_loop_map()``) gives its ``step``. The map is
        called on a stack of ``M = (1 + n_separations) * B`` states: the ``B`` reference states
        first, then each block of ``B`` perturbed copies (row ``b`` of every block belongs to
        sample ``b``). A map with per-sample parameters can tile them with
        ``np.tile(p, M // B)``.
    x0 : array_like, shape (B, n) or (n,)
        Initial states (finite).
    steps : int
        Total number of steps, including the transient.
    transient : int
        Steps of the reference orbit discarded before the measurement starts (< ``steps``).
    d0 : float
        Length of the separation after every renormalisation.
    renorm_every : int
        Steps between renormalisations.
    n_separations : int
        Independent random initial separations per initial state.
    dt : float
        Time per step: exponents are returned per unit time (``dt = 1``: per step).
    rng : numpy.random.Generator, optional
        Draws the separation directions (default ``seqbook.config.rng(0)``).

    Returns
    -------
    ndarray, shape (B, n_separations)
        One exponent per initial state and separation.
    """
    from seqbook.config import rng as make_rng

    step, _ = as_map(step)
    x0 = as_states(x0, "x0")
    renorm_every = positive_int(renorm_every, "renorm_every")
    n_separations = positive_int(n_separations, "n_separations")
    steps, transient = _check_steps(steps, transient, renorm_every)
    d0 = positive_float(d0, "d0")
    dt = positive_float(dt, "dt")
    lam, _ = renormalised_growth(
        step,
        x0,
        steps=steps,
        transient=transient,
        d0=float(d0),
        renorm_every=renorm_every,
        n_separations=n_separations,
        rng=make_rng(0) if rng is None else check_generator("rng", rng),
        subnet=np.arange(x0.shape[1]),
        conditional=False,
        record=False,
    )
    return lam / dt


def lyapunov_from_derivative(
    step: Callable[[np.ndarray], np.ndarray],
    derivative: Callable[[np.ndarray], np.ndarray],
    x0,
    *,
    steps: int,
    transient: int = 0,
) -> np.ndarray:
    """Lyapunov exponent of a one-dimensional map as the orbit average of ``ln |F'(x)|``.

    Parameters
    ----------
    step, derivative : callable
        ``F`` and ``F'``, both elementwise on arrays of shape ``(B,)``.
    x0 : array_like, shape (B,)
        Initial conditions.
    steps, transient : int
        Total steps and the discarded transient (< ``steps``).

    Returns
    -------
    ndarray, shape (B,)
    """
    x = np.array(x0, dtype=float).ravel()
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError(f"x0 must be a non-empty array of finite values, got {x0!r}")
    steps, transient = _check_steps(steps, transient)
    for _ in range(transient):
        x = step(x)
    total = np.zeros_like(x)
    tiny = np.finfo(float).tiny
    for _ in range(steps - transient):
        # lambda = <ln |F'(x_t)|> along the orbit
        total += np.log(np.maximum(np.abs(derivative(x)), tiny))
        x = step(x)
    check_finite_step(x, steps)
    return total / (steps - transient)


def lyapunov_spectrum(
    step: Callable[[np.ndarray], np.ndarray],
    jacobian: Callable[[np.ndarray], np.ndarray] | None = None,
    x0=None,
    *,
    steps: int,
    transient: int = 0,
    n_exponents: int | None = None,
    reorth_every: int = 1,
    dt: float = 1.0,
    rng: np.random.Generator | None = None,
    return_history: bool = False,
):
    """The ``k`` largest Lyapunov exponents by repeated QR of tangent vectors (batched).

    Parameters
    ----------
    step : callable, ClosedLoop or model
        ``step(x)``, ``x`` of shape ``(B, n)`` → ``(B, n)``; or a ``ClosedLoop`` (or a model,
        through ``closed_loop_map()``), whose ``jacobian`` is used: then call
        ``lyapunov_spectrum(closed_loop, x0, steps=...)``.
    jacobian : callable
        ``jacobian(x)``, ``x`` of shape ``(B, n)`` → ``d step / d x`` of shape ``(B, n, n)``.
    x0 : array_like, shape (B, n) or (n,)
        Initial states.
    steps, transient : int
        Total steps and the discarded transient (< ``steps``).
    n_exponents : int, optional
        How many exponents (default ``n``).
    reorth_every : int
        Steps between QR re-orthonormalisations.
    dt : float
        Time per step (exponents per unit time).
    rng : numpy.random.Generator, optional
        Draws the initial orthonormal frame.
    return_history : bool
        Also return the running estimates after every QR, shape ``(n_qr, B, k)``.

    Returns
    -------
    ndarray, shape (B, k)
        Exponents of every initial state, in decreasing order.
    """
    from seqbook.config import rng as make_rng

    if x0 is None and jacobian is not None and not callable(jacobian):
        jacobian, x0 = None, jacobian  # lyapunov_spectrum(closed_loop, x0, ...)
    step, jacobian = as_map(step, jacobian)
    if not callable(jacobian):
        raise TypeError(
            "jacobian must be a function jacobian(x) -> (B, n, n) (a ClosedLoop without one "
            f"cannot give a spectrum), got {type(jacobian).__name__}"
        )
    if x0 is None:
        raise TypeError("lyapunov_spectrum needs the initial states x0")
    dt = positive_float(dt, "dt")
    x = as_states(x0, "x0")
    B, n = x.shape
    k = n if n_exponents is None else positive_int(n_exponents, "n_exponents")
    if k > n:
        raise ValueError(f"n_exponents must be <= n = {n}, got {k}")
    reorth_every = positive_int(reorth_every, "reorth_every")
    steps, transient = _check_steps(steps, transient, reorth_every)
    rng = make_rng(0) if rng is None else check_generator("rng", rng)
    for _ in range(transient):
        x = step(x)
    check_finite_step(x, transient)
    Q, _ = np.linalg.qr(rng.standard_normal((B, n, k)))
    log_r = np.zeros((B, k))
    hist = []
    n_measure = steps - transient
    for t in range(1, n_measure + 1):
        J = jacobian(x)
        Q = J @ Q
        x = step(x)
        if t % reorth_every == 0 or t == n_measure:
            check_finite_step(x, transient + t)
            Q, Rm = np.linalg.qr(Q)
            diag = np.abs(np.diagonal(Rm, axis1=1, axis2=2))
            if np.any(diag == 0.0):
                raise ValueError(
                    f"a tangent vector collapsed to zero at step {transient + t}: use a smaller "
                    f"reorth_every (got {reorth_every})"
                )
            # lambda_i = (1/t) sum ln |R_ii|
            log_r += np.log(diag)
            if return_history:
                hist.append(log_r / (t * dt))
    lam = -np.sort(-log_r / (n_measure * dt), axis=1)
    if return_history:
        return lam, np.stack(hist)
    return lam


@dataclass
class NetworkMLE:
    """Per-sample maximum Lyapunov exponents of one subnetwork.

    Attributes
    ----------
    exponents : ndarray, shape (n_samples,)
        One estimate per random initial state and separation (per step, or per unit time).
    method : str
        ``"projection"`` or ``"conditional"``.
    subnet : ndarray of int
        The measured components.
    history : ndarray, shape (n_renorm, n_samples), optional
        Running estimates after every renormalisation (when ``record=True``).
    steps, transient : int
    """

    exponents: np.ndarray
    method: str
    subnet: np.ndarray
    steps: int
    transient: int
    history: np.ndarray | None = field(default=None, repr=False)

    @property
    def mean(self) -> float:
        return float(np.mean(self.exponents))

    @property
    def fraction_positive(self) -> float:
        return float(np.mean(self.exponents > 0))

    def __str__(self) -> str:
        return (
            f"NetworkMLE({self.method}, {self.subnet.size} units): mean {self.mean:+.6f}, "
            f"{100 * self.fraction_positive:.0f} % positive over {self.exponents.size} samples"
        )


def _as_closed_loop(model_or_closedloop, closed_loop_kwargs):
    from seqbook.nn.closed_loop import ClosedLoop

    if isinstance(model_or_closedloop, ClosedLoop):
        return model_or_closedloop
    if hasattr(model_or_closedloop, "closed_loop_map"):
        cl = model_or_closedloop.closed_loop_map(**(closed_loop_kwargs or {}))
        if not isinstance(cl, ClosedLoop):
            raise TypeError(f"closed_loop_map() must return a ClosedLoop, got {type(cl).__name__}")
        return cl
    raise TypeError(
        "model_or_closedloop must be a ClosedLoop or a model with closed_loop_map(), "
        f"got {type(model_or_closedloop).__name__}"
    )


def network_mle(
    model_or_closedloop,
    subnet="all",
    *,
    method: str = "projection",
    steps: int = 100_000,
    n_samples: int = 100,
    transient: int = 0,
    d0: float = 1e-8,
    renorm_every: int = 10,
    x0=None,
    rng: np.random.Generator | None = None,
    dt: float = 1.0,
    record: bool = False,
    closed_loop_kwargs: dict | None = None,
) -> NetworkMLE:
    """Maximum Lyapunov exponent of a subnetwork of a closed-loop network (Tani 2014, appendix).

    Parameters
    ----------
    model_or_closedloop : ClosedLoop or model
        A :class:`seqbook.nn.closed_loop.ClosedLoop` or a model with ``closed_loop_map()``
        (called with ``closed_loop_kwargs``).
    subnet : str or array_like of int
        A group name of the closed loop (``"slow"``, ``"fast"``, ``"all"``, ...) or indices.
    method : {"projection", "conditional"}
        See the module docstring.
    steps : int
        Closed-loop steps per sample, including ``transient``.
    n_samples : int
        Number of random initial states (one random separation each); ignored if ``x0`` given.
    transient : int
        Steps discarded before measuring.
    d0, renorm_every :
        Separation length and steps between renormalisations.
    x0 : array_like, shape (n_samples, n), optional
        Initial states (default: ``sample_state`` of the closed loop, or standard normal).
    rng : numpy.random.Generator, optional
        Draws initial states and separations (default ``seqbook.config.rng(0)``).
    dt : float
        Time per step.
    record : bool
        Keep the running estimates after every renormalisation.

    Returns
    -------
    NetworkMLE
        ``exponents`` of shape ``(n_samples,)``, ``mean``, ``fraction_positive``.
    """
    from seqbook.config import rng as make_rng

    cl = _as_closed_loop(model_or_closedloop, closed_loop_kwargs)
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if isinstance(subnet, str):
        idx = cl.subnet(subnet)
    else:
        idx = as_index(subnet, cl.n, "subnet")
    renorm_every = positive_int(renorm_every, "renorm_every")
    steps, transient = _check_steps(steps, transient, renorm_every)
    d0 = positive_float(d0, "d0")
    dt = positive_float(dt, "dt")
    rng = make_rng(0) if rng is None else check_generator("rng", rng)
    if x0 is None:
        n_samples = positive_int(n_samples, "n_samples")
        if cl.sample_state is not None:
            x0 = cl.sample_state(n_samples, rng)
        else:
            x0 = rng.standard_normal((n_samples, cl.n))
    x0 = as_states(x0, "x0", n=cl.n)
    lam, hist = renormalised_growth(
        cl.step,
        x0,
        steps=steps,
        transient=transient,
        d0=float(d0),
        renorm_every=renorm_every,
        n_separations=1,
        rng=rng,
        subnet=idx,
        conditional=(method == "conditional"),
        record=record,
    )
    return NetworkMLE(
        exponents=lam[:, 0] / dt,
        method=method,
        subnet=idx,
        steps=steps,
        transient=transient,
        history=None if hist is None else hist[:, 0, :] / dt,
    )


#: the former private name of :func:`renormalised_growth`
_benettin = renormalised_growth

__all__ = [
    "max_lyapunov",
    "renormalised_growth",
    "lyapunov_from_derivative",
    "lyapunov_spectrum",
    "network_mle",
    "NetworkMLE",
    "METHODS",
]
