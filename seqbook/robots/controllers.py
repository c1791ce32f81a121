"""Small vectorised controllers for the mobile robot: B continuous-time RNNs at once.

A CTRNN (Beer 1995; the unit of Paine & Tani 2005 and Tani, Nishimoto & Paine 2008, Sec. 4)

.. math::  \\tau_i \\dot u_i = -u_i + \\sum_j W_{ij} a_j + \\sum_k W^{in}_{ik} s_k + b_i,
           \\qquad a_i = \\sigma(u_i)

is integrated with the robot's time step (explicit Euler). Two motor units read the neurons,
``m = sigma(W_out a + b_out)``, and set the wheel speeds ``max_speed (2 m - 1)``. Every
parameter carries a leading batch axis, so one object drives a whole population.
"""

from __future__ import annotations

import numpy as np

__all__ = ["CTRNNController", "random_navigators"]


def _sigmoid(x):
    return 0.5 * (1.0 + np.tanh(0.5 * x))


class CTRNNController:
    """B CTRNNs mapping proximity sensors to wheel speeds.

    Parameters
    ----------
    W : ndarray, shape (B, N, N)
        Recurrent weights.
    W_in : ndarray, shape (B, N, S)
        Sensor weights.
    b : ndarray, shape (B, N)
        Biases.
    tau : ndarray, shape (B, N)
        Time constants in units of the time step ``dt`` (``tau >= 1``).
    W_out : ndarray, shape (B, 2, N)
        Weights from the neurons to the left and right motor units.
    b_out : ndarray, shape (B, 2)
    max_speed : float
        Wheel speed (m/s) at motor activation 1 (activation 0 gives ``-max_speed``).
    u0 : ndarray, shape (B, N), optional
        Initial potentials (default zeros).
    """

    def __init__(self, W, W_in, b, tau, W_out, b_out, max_speed: float, u0=None):
        W, W_in, b, tau = (np.asarray(a, dtype=float) for a in (W, W_in, b, tau))
        W_out, b_out = np.asarray(W_out, dtype=float), np.asarray(b_out, dtype=float)
        if W.ndim != 3 or W.shape[1] != W.shape[2]:
            raise ValueError(f"W must have shape (B, N, N), got {W.shape}")
        B, N = W.shape[:2]
        if W_in.ndim != 3 or W_in.shape[:2] != (B, N):
            raise ValueError(f"W_in must have shape ({B}, {N}, n_sensors), got {W_in.shape}")
        expect = {"b": (B, N), "tau": (B, N), "W_out": (B, 2, N), "b_out": (B, 2)}
        for name, arr in (("b", b), ("tau", tau), ("W_out", W_out), ("b_out", b_out)):
            if arr.shape != expect[name]:
                raise ValueError(f"{name} must have shape {expect[name]}, got {arr.shape}")
        for name, arr in (("W", W), ("W_in", W_in), ("b", b), ("tau", tau), ("W_out", W_out),
                          ("b_out", b_out)):  # fmt: skip
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must be finite")
        if np.any(tau < 1.0):
            raise ValueError(f"tau must be >= 1 (in time steps), got min {tau.min()}")
        if not np.isfinite(max_speed) or max_speed <= 0:
            raise ValueError(f"max_speed must be positive, got {max_speed}")
        self.W, self.W_in, self.b, self.tau = W, W_in, b, tau
        self.W_out, self.b_out, self.max_speed = W_out, b_out, float(max_speed)
        self.u0 = np.zeros((B, N)) if u0 is None else np.array(u0, dtype=float)
        if self.u0.shape != (B, N):
            raise ValueError(f"u0 must have shape {(B, N)}, got {self.u0.shape}")
        self.reset()

    @property
    def batch(self) -> int:
        return self.W.shape[0]

    def reset(self) -> None:
        """Set the potentials back to ``u0``."""
        self.u = self.u0.copy()

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """One Euler step from sensors ``s`` (B, S); returns wheel speeds (B, 2) in m/s."""
        a = _sigmoid(self.u)
        # tau du/dt = -u + W a + W_in s + b   (Euler, dt = 1 step)
        net = np.einsum("bij,bj->bi", self.W, a) + np.einsum("bik,bk->bi", self.W_in, s) + self.b
        self.u = self.u + (-self.u + net) / self.tau
        a = _sigmoid(self.u)
        m = _sigmoid(np.einsum("bmi,bi->bm", self.W_out, a) + self.b_out)
        return self.max_speed * (2.0 * m - 1.0)


def random_navigators(
    B: int,
    rng: np.random.Generator,
    max_speed: float = 0.2,
    n_neurons: int = 5,
    gain: float = 3.0,
    drive: float = 0.5,
    spread: float = 0.5,
    turn_bias: float = 1.0,
) -> CTRNNController:
    """B random 8-sensor CTRNNs that drive forward, steer away from walls and turn at random.

    Neurons 0 and 1 act as left/right motor neurons: each gets a wall-avoiding sensor pattern
    (a wall on the left excites the left-wheel neuron and inhibits the right one) scaled by
    ``gain``, plus random sensor weights (standard deviation ``spread``) and an opposite random
    bias (standard deviation ``turn_bias``) that makes the network prefer one side. The other
    neurons are random hidden neurons with slow time constants (5 to 50 steps) feeding both
    motors, so different networks choose different branches at the junctions. With the
    defaults in :func:`seqbook.robots.mobile.make_maze`, about half of the robots reach a goal
    within 400 steps, spread over all 8 goals.

    Parameters
    ----------
    B : int
        Number of controllers.
    rng : numpy.random.Generator
    max_speed : float
        Wheel speed scale (m/s).
    n_neurons : int
        Neurons per network (at least 3).
    gain : float
        Strength of the wall-avoiding sensor pattern.
    drive : float
        Forward drive: the motor bias is ``drive - 2 +`` noise (0 means no net drive at rest).
    spread : float
        Standard deviation of the random weights.
    turn_bias : float
        Standard deviation of the random left/right preference.
    """
    N, S = int(n_neurons), 8
    if N < 3:
        raise ValueError(f"n_neurons must be >= 3, got {n_neurons}")
    # sensors: L90, L45, L10, R10, R45, R90, rear right, rear left (KHEPERA_ANGLES)
    avoid = gain * np.array([1.0, 1.5, 2.0, -2.0, -1.5, -1.0, 0.0, 0.0])
    W_in = spread * rng.normal(0.0, 1.0, (B, N, S))
    W_in[:, 0] += avoid
    W_in[:, 1] -= avoid
    W = spread * rng.normal(0.0, 1.0, (B, N, N))
    b = rng.normal(0.0, 1.0, (B, N))
    pref = turn_bias * rng.standard_normal(B)
    b[:, 0] += pref
    b[:, 1] -= pref
    tau = np.concatenate(
        [rng.uniform(1.0, 3.0, (B, 2)), np.exp(rng.uniform(np.log(5.0), np.log(50.0), (B, N - 2)))],
        axis=1,
    )
    W_out = np.zeros((B, 2, N))
    W_out[:, 0, 0] = 4.0
    W_out[:, 1, 1] = 4.0
    W_out[:, :, 2:] = spread * rng.normal(0.0, 1.0, (B, 2, N - 2))
    b_out = drive - 2.0 + 0.3 * rng.standard_normal((B, 2))
    return CTRNNController(W, W_in, b, tau, W_out, b_out, max_speed)
