"""A training loop for any model with ``loss_and_grad(batch, **kw) -> (loss, grads)``.

>>> history = fit(model, batch, SGD(lr=0.1, momentum=0.9), epochs=2000)   # doctest: +SKIP

Divergence stops training with an error that names the epoch and what became non-finite:
``FloatingPointError("epoch 312: gradient of 'W' has non-finite entries (nan) ...")``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from seqbook.nn._checks import check_int


def _first_nonfinite(arrays: dict[str, np.ndarray]) -> tuple[str, float] | None:
    for k, v in arrays.items():
        if not np.all(np.isfinite(v)):
            bad = v[~np.isfinite(v)].ravel()[0]
            return k, float(bad)
    return None


def fit(
    model,
    batch,
    optimizer,
    epochs: int,
    loss_kwargs: dict | None = None,
    keys=None,
    callback: Callable[[int, float], bool | None] | None = None,
    progress: bool = False,
    desc: str = "training",
) -> np.ndarray:
    """Full-batch training: ``epochs`` gradient steps of ``optimizer`` on ``batch``.

    Parameters
    ----------
    model
        Any seqbook.nn model (``params`` and ``loss_and_grad``).
    batch : Batch
    optimizer : SGD or Adam
    epochs : int
    loss_kwargs : dict, optional
        Extra keyword arguments of ``loss_and_grad`` (e.g. ``{"mix": 0.9}``).
    keys : iterable of str, optional
        Parameters to train (default all; e.g. ``["W", "c0"]``).
    callback : callable, optional
        ``callback(epoch, loss)`` after each update; returning ``True`` stops early.
    progress : bool
        tqdm progress bar on stderr.

    Returns
    -------
    ndarray, shape (epochs_run,)
        Loss before each update.

    Raises
    ------
    FloatingPointError
        When the loss, a gradient or a parameter becomes NaN/inf; the message names the epoch and
        the parameter (or gradient).
    """
    epochs = check_int("epochs", epochs)
    kw = dict(loss_kwargs or {})
    history = np.empty(epochs)
    it = range(epochs)
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(it, desc=desc, leave=False)
    n = 0
    for epoch in it:
        loss, grads = model.loss_and_grad(batch, **kw)
        if not np.isfinite(loss):
            bad = _first_nonfinite(model.params)
            gbad = _first_nonfinite(grads)
            where = (
                f"parameter {bad[0]!r} is non-finite ({bad[1]})"
                if bad
                else f"gradient of {gbad[0]!r} is non-finite ({gbad[1]})"
                if gbad
                else "all parameters are finite (the forward pass overflowed)"
            )
            raise FloatingPointError(f"epoch {epoch}: loss is {loss}; {where}")
        gbad = _first_nonfinite(grads if keys is None else {k: grads[k] for k in keys})
        if gbad:
            raise FloatingPointError(
                f"epoch {epoch}: gradient of {gbad[0]!r} has non-finite entries ({gbad[1]}); "
                f"loss was {loss}"
            )
        history[epoch] = loss
        n = epoch + 1
        optimizer.step(model.params, grads, keys)
        bad = _first_nonfinite(model.params)
        if bad:
            raise FloatingPointError(
                f"epoch {epoch}: parameter {bad[0]!r} became non-finite ({bad[1]}) after the "
                f"update; loss was {loss}"
            )
        if progress:
            it.set_postfix(loss=f"{loss:.3g}", refresh=False)
        if callback is not None and callback(epoch, loss):
            break
    return history[:n]
