"""seqbook.nn — recurrent models with hand-written BPTT, optimisers and gradient checks.

Models (the contract of :mod:`seqbook.nn.contract`: ``params`` dict, ``forward``,
``loss_and_grad(batch) -> (loss, grads)``, ``generate``, the step API ``initial_state`` /
``step`` with a :class:`State`, unit groups for hooks, recognition, ``closed_loop_map() ->
ClosedLoop``, ``save``/``load``, a ``__repr__``):

* :class:`CTRNN` — leaky-integrator units, per-unit τ (τ = 1: Elman), learned initial states.
* :class:`JordanCTRNN` — Tani, Nishimoto & Paine (2008) §3.1: integrated bottom layer, learned
  initial context per sequence, recognition by initial-context search.
* :class:`MTRNN` — multiple timescales (io / fast / slow), softmax output groups with KL, level
  connectivity, closed-loop mix ratio, learned intention states.
* :class:`RNNPB` — parametric-bias RNN (Tani & Ito 2003), PB regression, :class:`OnlinePBRegressor`,
  binding of two RNNPBs through PB.

Building blocks: :class:`Batch`, :func:`pad_batch`, :func:`next_step_batch`; :class:`SGD`
(the papers' momentum rule), :class:`Adam`; :func:`fit`; :func:`gradcheck`; ``activations``,
``losses``, ``init``; :class:`ClosedLoop` (the contract with ``seqbook.dynamics``).

Example
-------
>>> import numpy as np
>>> import seqbook.nn as nn
>>> t = np.arange(31)
>>> seqs = 0.8 * np.stack([np.sin(2 * np.pi * t / 15), np.cos(2 * np.pi * t / 15)], -1)[None]
>>> net = nn.CTRNN(2, 10, 2, tau=2.0, n_seq=1, c0_units=[0, 1], rng=np.random.default_rng(0))
>>> history = nn.fit(net, nn.next_step_batch(seqs), nn.Adam(0.02), epochs=300)
>>> bool(history[-1] < 0.05 * history[0])
True
>>> state = net.initial_state(index=[0])
>>> y, state = net.step(seqs[:, 0], state)
>>> np.allclose(y, net.forward(seqs[:, :1], index=[0])["y"][:, 0])
True
"""

from seqbook.nn import activations, contract, experts, init, losses
from seqbook.nn.batch import Batch, next_step_batch, pad_batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.contract import RecurrentModel
from seqbook.nn.ctrnn import CTRNN
from seqbook.nn.gated import GatedNet  # Droniou et al. 2014 (chapter 12)
from seqbook.nn.gradcheck import format_report, gradcheck, worst
from seqbook.nn.jordan_ctrnn import JordanCTRNN
from seqbook.nn.mtrnn import MTRNN
from seqbook.nn.optim import SGD, Adam
from seqbook.nn.rnnpb import RNNPB, OnlinePBRegressor, fit_bound
from seqbook.nn.som import KohonenMap
from seqbook.nn.state import State
from seqbook.nn.train import fit

__all__ = [
    "CTRNN",
    "GatedNet",
    "JordanCTRNN",
    "KohonenMap",
    "MTRNN",
    "OnlinePBRegressor",
    "RNNPB",
    "SGD",
    "Adam",
    "State",
    "Batch",
    "ClosedLoop",
    "RecurrentModel",
    "activations",
    "contract",
    "experts",
    "fit",
    "fit_bound",
    "format_report",
    "gradcheck",
    "init",
    "losses",
    "next_step_batch",
    "pad_batch",
    "worst",
]
