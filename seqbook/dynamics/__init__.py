"""seqbook.dynamics: fixed points, bifurcations, Lyapunov exponents, symbolic dynamics.

The tools work on plain vectorised functions (``step(x)`` with ``x`` of shape ``(B, n)``) or on
a :class:`seqbook.nn.closed_loop.ClosedLoop`, the autonomous map that every recurrent model of
``seqbook.nn`` offers through ``model.closed_loop_map()``.

Modules
-------
fixed_points  Newton for fixed points of maps and equilibria of flows; eigenvalues; stability type
bifurcation   continuation of fixed points (natural, pseudo-arclength), bifurcation detection,
              orbit diagrams of one-dimensional maps
lyapunov      maximum Lyapunov exponent (Benettin), spectrum by QR, subnetwork MLE (two readings)
symbolic      partitions into symbols, transition matrices, block entropies and entropy rates
systems       reference systems: logistic map, tanh map, self-connected neuron, chaotic CTRNN,
              slow/fast network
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
