"""Dead units for every recurrent model of ``seqbook.nn``, as weight masks.

A dead unit still computes its potential, but nothing reads it: every weight *from* it is set
to 0 in a copy of the model (the original is left alone). Which weights those are follows the
model's unit layout (``model.unit_groups()``):

- ``CTRNN`` / ``MTRNN``: the unit's column of the recurrent weights ``W`` (and of the readout
  ``W_out`` of a CTRNN; an MTRNN reads its output from the I/O units themselves, so those are
  not offered as fault units by ``seqbook.compare``);
- ``JordanCTRNN`` / ``RNNPB``: a hidden unit's column of ``W_U`` (hidden → bottom layer), a
  bottom unit's (context or sensory) column of ``W_H`` (bottom → hidden);
- ``GatedNet`` (Droniou et al. 2014): an ``xi`` unit's columns of ``W_xi`` and ``W_m`` (its
  memory trace), a ``g`` unit's column of ``W_g2``, a ``xi_tilde`` unit's column of ``W_out``.

The self-organising memory has its own faults (``SequenceMemory.disable``).

Example
-------
>>> import numpy as np
>>> from seqbook import nn
>>> net = nn.CTRNN(2, 6, 2, rng=np.random.default_rng(0))
>>> broken = dead_units_copy(net, [1, 4])
>>> bool(np.all(broken.params["W"][:, [1, 4]] == 0) and np.all(broken.params["W_out"][:, [1, 4]] == 0))
True
>>> bool(np.all(net.params["W"][:, 1] != 0))             # the original is untouched
True
"""

from __future__ import annotations

import numpy as np

__all__ = ["dead_units_copy"]


def dead_units_copy(model, dead):
    """A copy of ``model`` in which the units ``dead`` (flat unit indices) send nothing.

    Parameters
    ----------
    model : CTRNN, MTRNN, JordanCTRNN, RNNPB or GatedNet
    dead : array_like of int
        Indices into the model's unit numbering (``model.unit_groups()["all"]``).

    Returns
    -------
    model
        An independent copy with the outgoing weights of ``dead`` set to 0.
    """
    if not hasattr(model, "unit_groups") or not hasattr(model, "copy"):
        raise TypeError(f"model must be a seqbook.nn model, got {type(model).__name__}")
    groups = model.unit_groups()
    n = groups["all"].size
    idx = np.asarray(dead)
    if idx.size == 0:
        return model.copy()
    if idx.dtype.kind not in "iu" or idx.ndim != 1 or idx.min() < 0 or idx.max() >= n:
        raise ValueError(f"dead must be 1-D unit indices in [0, {n}), got {dead!r}")
    new = model.copy()
    p = new.params
    if "W_U" in p:  # Jordan-type: bottom units, then hidden units, then PB
        nb, nh = groups["bottom"].size, groups["hidden"].size
        if np.any(idx >= nb + nh):
            raise ValueError(
                f"units {idx[idx >= nb + nh].tolist()} are parametric-bias units (an intention, "
                "not a neuron that can die); choose bottom or hidden units"
            )
        p["W_H"][:, idx[idx < nb]] = 0.0
        p["W_U"][:, idx[idx >= nb] - nb] = 0.0
    elif "W_g2" in p:  # the gated network: io, memory, xi, g, xi_tilde, code (in that order)
        allowed = np.concatenate([groups["xi"], groups["g"], groups["xi_tilde"]])
        if not np.all(np.isin(idx, allowed)):
            raise ValueError(
                "the gated network's units that can die are xi, g and xi_tilde (the I/O, the "
                "memory trace and the action code are not neurons of a layer)"
            )
        xi = idx[np.isin(idx, groups["xi"])] - groups["xi"][0]
        g = idx[np.isin(idx, groups["g"])] - groups["g"][0]
        xt = idx[np.isin(idx, groups["xi_tilde"])] - groups["xi_tilde"][0]
        p["W_xi"][:, xi] = 0.0  # xi -> the factors of the lower gated net
        p["W_m"][:, xi] = 0.0  # ... and, through its memory trace, -> the upper net
        p["W_g2"][:, g] = 0.0  # g -> the factors of the lower gated net
        p["W_out"][:, xt] = 0.0  # xi_tilde -> the velocity decoder
    elif "W" in p:  # leaky nets: one layer of units
        p["W"][:, idx] = 0.0
        if "W_out" in p:
            p["W_out"][:, idx] = 0.0
    else:
        raise TypeError(f"no fault rule for {type(model).__name__} (params {sorted(p)})")
    return new
