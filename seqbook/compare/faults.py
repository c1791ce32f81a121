"""Dead units for every recurrent model of ``seqbook.nn``, as weight masks.

A dead unit still computes its potential, but nothing reads it: every weight *from* it is set
to 0 in a copy of the model (the original is left alone). Which weights those are follows the
model's unit layout (``model.unit_groups()``):

- ``CTRNN`` / ``MTRNN``: the unit's column of the recurrent weights ``W`` (and of the readout
  ``W_out`` of a CTRNN; an MTRNN reads its output from the I/O units themselves, so those are
  not offered as fault units by ``seqbook.compare``);
- ``JordanCTRNN`` / ``RNNPB``: a hidden unit's column of ``W_U`` (hidden → bottom layer), a
  bottom unit's (context or sensory) column of ``W_H`` (bottom → hidden).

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
    model : CTRNN, MTRNN, JordanCTRNN or RNNPB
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
    elif "W" in p:  # leaky nets: one layer of units
        p["W"][:, idx] = 0.0
        if "W_out" in p:
            p["W_out"][:, idx] = 0.0
    else:
        raise TypeError(f"no fault rule for {type(model).__name__} (params {sorted(p)})")
    return new
