"""Jordan-type CTRNN with initial-context goal encoding (Tani, Nishimoto & Paine 2008, §3.1).

See :mod:`seqbook.nn._jordan` for the equations. The bottom layer (sensory prediction a_Bx and
context a_Bc) integrates the upper layer's output with time constant τ and input coefficient α
(Eq. 2-3); each training sequence has its own initial context on ``c0_units`` (the paper adapts 2
context units and fixes the others at 0.5), learned by the error back-propagated to step 0 (Eq. 5).

Parameters (``model.params``)
-----------------------------
``W_H`` (n_hidden, n_x + n_context), ``b_H`` (n_hidden,), ``W_U`` (n_x + n_context, n_hidden),
``b_U`` (n_x + n_context,), ``c0`` (n_seq, len(c0_units)) — the initial *potentials* (logits)
of the adapted context units; 0 is the neutral activation 0.5.

Example
-------
Two sequences from two learned initial contexts; recognition finds which one was shown:

>>> import numpy as np
>>> t = np.arange(26)[None, :, None]
>>> seqs = 0.5 + 0.3 * np.concatenate([np.sin(t / 4 + [[[0.0]], [[2.0]]]), np.cos(t / 4 + [[[0.0]], [[2.0]]])], -1)
>>> from seqbook.nn import Adam, fit, next_step_batch
>>> net = JordanCTRNN(2, 12, 6, tau=2.0, alpha=0.1, n_seq=2, rng=np.random.default_rng(0))
>>> history = fit(net, next_step_batch(seqs), Adam(0.02), epochs=300)
>>> bool(history[-1] < 0.2 * history[0])
True
>>> c0, hist = net.infer_initial_state(seqs[1:], iterations=150, lr=0.1)
>>> int(np.argmin(np.linalg.norm(net.params["c0"] - c0, axis=1)))
1
"""

from __future__ import annotations

import numpy as np

from seqbook.nn._jordan import JordanNet
from seqbook.nn.closed_loop import ClosedLoop


class JordanCTRNN(JordanNet):
    """Jordan-type CTRNN (Tani et al. 2008, §3.1).

    Parameters
    ----------
    n_x : int
        Sensory units (input = prediction), e.g. 10 (2 head + 8 arm angles), values in (0, 1).
    n_hidden : int
        Hidden units (paper: 20).
    n_context : int
        Context units (paper: 20).
    tau : float or array (n_x + n_context,)
        Time constants of the bottom units, >= 1 (not given in the paper).
    alpha : float
        Input force coefficient α > 0 of Eq. 2. The fixed point of Eq. 2 is
        ``u_B = (a_U - 0.5)/α``, so the bottom activations can only reach
        ``σ(±0.5/α)``: α = 1 confines them to (0.38, 0.62); α = 0.1 (default) to (0.007, 0.993).
        The paper does not give its value [choice].
    n_seq : int
        Training sequences (rows of ``c0``).
    c0_units : None, bool mask (n_context,) or indices into the context units
        Context units with a learned initial state (paper: 2).
    weight_scale : float
        Gain of the Glorot-uniform initial weights.
    dtype : float32 or float64
    rng : numpy.random.Generator, optional
    W_H_mask : 0/1 array (n_hidden, n_x + n_context), optional
        Connectivity of ``W_H`` (0 = cut; kept at 0 in training). See :meth:`lesioned`.
    W_U_mask : 0/1 array (n_x + n_context, n_hidden), optional
        Connectivity of ``W_U``.
    """

    def __init__(
        self,
        n_x: int,
        n_hidden: int,
        n_context: int,
        tau=2.0,
        alpha: float = 0.1,
        n_seq: int = 1,
        c0_units=(0, 1),
        weight_scale: float = 1.0,
        dtype=np.float64,
        rng: np.random.Generator | None = None,
        W_H_mask=None,
        W_U_mask=None,
    ):
        super().__init__(
            n_x=n_x,
            n_hidden=n_hidden,
            n_context=n_context,
            n_pb=0,
            integrate=True,
            tau=tau,
            alpha=alpha,
            n_seq=n_seq,
            c0_units=c0_units,
            weight_scale=weight_scale,
            dtype=dtype,
            rng=rng,
            W_H_mask=W_H_mask,
            W_U_mask=W_U_mask,
        )
        self.config = {k: v for k, v in self._cfg.items() if k != "n_pb"}

    def closed_loop_map(self) -> ClosedLoop:
        """The autonomous map on the bottom potentials ``u_B = [u_Bx; u_Bc]`` (closed loop).

        Groups: ``"io"`` (sensory units), ``"context"``, ``"c0"`` (adapted context units).
        """
        return self._closed_loop(None, None)
