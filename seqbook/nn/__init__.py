"""seqbook.nn — recurrent models with hand-written BPTT, optimisers and gradient checks.

Models (each: ``params`` dict, ``forward``, ``loss_and_grad(batch) -> (loss, grads)``,
``generate``, recognition, ``closed_loop_map() -> ClosedLoop``, ``save``/``load``):

* :class:`CTRNN` — leaky-integrator units, per-unit τ (τ = 1: Elman), learned initial states.

Building blocks: :class:`Batch`, :func:`pad_batch`, :func:`next_step_batch`; :class:`SGD`
(the papers' momentum rule), :class:`Adam`; :func:`fit`; :func:`gradcheck`; ``activations``,
``losses``, ``init``; :class:`ClosedLoop` (the contract with ``seqbook.dynamics``).
"""

from seqbook.nn import activations, init, losses
from seqbook.nn.batch import Batch, next_step_batch, pad_batch
from seqbook.nn.closed_loop import ClosedLoop
from seqbook.nn.ctrnn import CTRNN
from seqbook.nn.gradcheck import format_report, gradcheck, worst
from seqbook.nn.optim import SGD, Adam
from seqbook.nn.train import fit

__all__ = [
    "CTRNN",
    "SGD",
    "Adam",
    "Batch",
    "ClosedLoop",
    "activations",
    "fit",
    "format_report",
    "gradcheck",
    "init",
    "losses",
    "next_step_batch",
    "pad_batch",
    "worst",
]
