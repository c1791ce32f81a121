"""seqbook.dynamics: fixed points, bifurcations, Lyapunov exponents, symbolic dynamics.

The tools for one map work on plain vectorised functions (``step(x)`` with ``x`` of shape
``(B, n)``), on a :class:`seqbook.nn.closed_loop.ClosedLoop` — the autonomous map that every
recurrent model of ``seqbook.nn`` offers through ``model.closed_loop_map()`` — or on the model
itself: ``newton``, ``find_fixed_points``, ``closed_loop_fixed_points``, ``max_lyapunov``,
``lyapunov_spectrum`` (which then uses the closed loop's Jacobian: ``lyapunov_spectrum(cl, x0,
steps=...)``) and ``network_mle``. The continuation and orbit-diagram tools follow a *family*
of maps ``F(x, p)`` through a parameter, and take that function.

Modules
-------
fixed_points  Newton for fixed points of maps and equilibria of flows; eigenvalues; stability type
bifurcation   continuation of fixed points (natural, pseudo-arclength), bifurcation detection,
              orbit diagrams of one-dimensional maps
lyapunov      maximum Lyapunov exponent (Benettin), spectrum by QR, subnetwork MLE (two readings)
symbolic      partitions into symbols, transition matrices, block entropies and entropy rates
systems       reference systems: logistic map, tanh map, self-connected neuron, chaotic CTRNN,
              slow/fast network

Example
-------
The logistic map ``x -> r x (1 - x)`` (a ``ClosedLoop``, like a trained model's): a stable fixed
point at ``1 - 1/r`` for r = 2.5, and chaos with exponent ln 2 at r = 4.

>>> import numpy as np
>>> import seqbook.dynamics as D
>>> from seqbook.dynamics.systems import logistic
>>> fp = D.find_fixed_points(logistic(2.5), np.array([[0.3], [0.9]]))
>>> fp.x.round(6).tolist(), fp.labels
([[0.6]], ['stable node'])
>>> mle = D.max_lyapunov(logistic(4.0), np.array([[0.3]]), steps=20000, transient=100)
>>> bool(abs(mle[0] - np.log(2)) < 0.01)
True
"""

from seqbook.dynamics.bifurcation import (
    Bifurcation,
    Branch,
    continue_arclength,
    continue_natural,
    iterate,
    orbit_diagram,
)
from seqbook.dynamics.fixed_points import (
    FixedPoints,
    classify,
    closed_loop_fixed_points,
    find_fixed_points,
    is_stable,
    newton,
    numerical_jacobian,
)
from seqbook.dynamics.lyapunov import (
    NetworkMLE,
    lyapunov_from_derivative,
    lyapunov_spectrum,
    max_lyapunov,
    network_mle,
    renormalised_growth,
)
from seqbook.dynamics.symbolic import (
    block_entropy,
    collapse_repeats,
    entropy_rate,
    markov_entropy_rate,
    sample_markov_chain,
    stationary_distribution,
    symbolize,
    transition_counts,
    transition_matrix,
)

__all__ = [
    "Bifurcation",
    "Branch",
    "FixedPoints",
    "NetworkMLE",
    "block_entropy",
    "classify",
    "closed_loop_fixed_points",
    "collapse_repeats",
    "continue_arclength",
    "continue_natural",
    "entropy_rate",
    "find_fixed_points",
    "is_stable",
    "iterate",
    "lyapunov_from_derivative",
    "lyapunov_spectrum",
    "markov_entropy_rate",
    "max_lyapunov",
    "network_mle",
    "newton",
    "numerical_jacobian",
    "orbit_diagram",
    "renormalised_growth",
    "sample_markov_chain",
    "stationary_distribution",
    "symbolize",
    "transition_counts",
    "transition_matrix",
]
