"""seqbook: neural models of temporal sequence learning for robots.

The library behind the notebook textbook. Every model, robot, tutor and analysis that a
chapter uses lives here, once, and is tested; the chapters narrate, run and plot.

Sub-packages
------------
nn          numpy recurrent models with hand-written BPTT, optimisers, gradient checks
selforg     the self-organising sequence memory of Araújo & Barreto (2002)
robots      PUMA 560, a small humanoid, a pymunk mobile robot and its numpy twin
tasks       scripted tutors that produce demonstrations
dynamics    fixed points, bifurcations, Lyapunov exponents, symbolic dynamics
experiments one module per reproduced experiment: ``run(scale, seed) -> Result``
viz         matplotlib figures and meshcat scenes
exercises   answer checks for the chapters' exercises
"""

__version__ = "0.1.0"

from seqbook import config  # noqa: E402
from seqbook._source import show_source  # noqa: E402

__all__ = ["__version__", "config", "show_source"]
