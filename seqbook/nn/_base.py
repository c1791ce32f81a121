"""Shared machinery of the recurrent models: config, checkpoints, batch preparation."""

from __future__ import annotations

import numpy as np

from seqbook.nn._checks import check_finite_array
from seqbook.nn.batch import Batch, next_step_batch

CONST_PREFIX = "const."


class ModelBase:
    """Base class: ``params``, ``dtype``, ``config`` (constructor arguments) and checkpoints.

    Subclasses set ``self.config`` (JSON-serialisable constructor arguments) and
    ``self.config_arrays`` (array-valued constructor arguments such as per-unit ``tau`` or
    connectivity masks), and keep every trainable array in ``self.params``.
    """

    params: dict[str, np.ndarray]
    dtype: np.dtype
    config: dict
    config_arrays: dict[str, np.ndarray]
    n_seq: int

    # ------------------------------------------------------------------ checkpoints
    def to_checkpoint(self) -> tuple[dict[str, np.ndarray], dict]:
        """``(arrays, meta)`` for :func:`seqbook.io.save`: params + constant arrays, JSON meta."""
        arrays = {k: np.array(v) for k, v in self.params.items()}
        for k, v in self.config_arrays.items():
            arrays[CONST_PREFIX + k] = np.asarray(v)
        meta = {"model_class": type(self).__name__, "config": dict(self.config)}
        return arrays, meta

    @classmethod
    def from_checkpoint(cls, arrays: dict[str, np.ndarray], meta: dict):
        """Rebuild a model from :meth:`to_checkpoint` output (or :func:`seqbook.io.load`)."""
        if meta.get("model_class") != cls.__name__:
            raise ValueError(
                f"checkpoint holds model_class {meta.get('model_class')!r}, expected {cls.__name__!r}"
            )
        cfg = dict(meta.get("config", {}))
        consts = {
            k[len(CONST_PREFIX) :]: v for k, v in arrays.items() if k.startswith(CONST_PREFIX)
        }
        params = {k: v for k, v in arrays.items() if not k.startswith(CONST_PREFIX)}
        model = cls(**cfg, **consts, rng=np.random.default_rng(0))
        if set(params) != set(model.params):
            raise ValueError(
                f"checkpoint params {sorted(params)} do not match {cls.__name__} params "
                f"{sorted(model.params)}"
            )
        for k, v in params.items():
            if v.shape != model.params[k].shape:
                raise ValueError(
                    f"checkpoint param {k!r} has shape {v.shape}, expected {model.params[k].shape}"
                )
            model.params[k] = np.array(v, dtype=model.dtype)
        return model

    def save(self, path) -> object:
        """Save to ``path`` with :func:`seqbook.io.save`; returns the path written."""
        from seqbook import io

        arrays, meta = self.to_checkpoint()
        return io.save(path, arrays, meta)

    @classmethod
    def load(cls, path):
        """Load a model saved with :meth:`save`."""
        from seqbook import io

        arrays, meta = io.load(path)
        return cls.from_checkpoint(arrays, meta)

    # ------------------------------------------------------------------ helpers
    def copy_params(self) -> dict[str, np.ndarray]:
        """Deep copy of ``params``."""
        return {k: v.copy() for k, v in self.params.items()}

    def _check_index(self, index, B: int) -> np.ndarray:
        idx = np.arange(B) if index is None else np.asarray(index)
        if idx.ndim == 0:
            idx = np.full(B, int(idx))
        if idx.shape != (B,) or idx.dtype.kind not in "iu":
            raise ValueError(f"index must be {B} integers, got {idx.dtype} shape {idx.shape}")
        per_seq = any(k in self.params for k in ("c0", "rho"))
        if idx.size and (idx.min() < 0 or (per_seq and idx.max() >= self.n_seq)):
            raise ValueError(
                f"index must lie in [0, n_seq={self.n_seq}) (one learned initial state per "
                f"training sequence), got values in [{idx.min()}, {idx.max()}]"
            )
        return idx.astype(int)

    def _check_batch(self, batch, n_in: int, n_out: int) -> Batch:
        if not isinstance(batch, Batch):
            raise TypeError(f"batch must be a seqbook.nn.Batch, got {type(batch).__name__}")
        if batch.inputs.shape[2] != n_in:
            raise ValueError(
                f"batch.inputs must have shape (B, T, {n_in}), got {batch.inputs.shape}"
            )
        if batch.targets.shape[2] != n_out:
            raise ValueError(
                f"batch.targets must have shape (B, T, {n_out}), got {batch.targets.shape}"
            )
        return batch

    def _buf(self, name: str, shape, dtype=None) -> np.ndarray:
        """A reusable work array, kept per model and overwritten by the next call.

        Fresh large arrays cost page faults on every call (the allocator hands big blocks back
        to the system); the forward/backward passes reuse these instead. Nothing computed is
        cached: each call fills its arrays anew.
        """
        dtype = self.dtype if dtype is None else dtype
        ws = self.__dict__.setdefault("_ws", {})
        arr = ws.get(name)
        if arr is None or arr.shape != tuple(shape) or arr.dtype != dtype:
            arr = np.empty(shape, dtype)
            ws[name] = arr
        return arr

    def _tb(self, x: np.ndarray, work: str | None = None) -> np.ndarray:
        """(B, T, n) -> contiguous (T, B, n) in the model dtype (into work array ``work``)."""
        xt = np.swapaxes(x, 0, 1)
        if work is None:
            return np.ascontiguousarray(xt, dtype=self.dtype)
        out = self._buf(work, xt.shape)
        out[...] = xt
        return out

    @staticmethod
    def _bt(x: np.ndarray) -> np.ndarray:
        """(T, B, n) -> a new contiguous (B, T, n) array (never a view of a work array)."""
        return np.swapaxes(x, 0, 1).copy()


def observed_batch(observed, n_in: int, n_out: int, mask=None):
    """Recognition input: a Batch or whole sequences (B, T, n) → (batch, dim_weight, step_mask).

    ``mask`` may be ``None``, a dims mask of shape (n_out,) (which output dims count) or a time
    mask of shape (B, T) multiplying the batch's own mask.
    """
    if isinstance(observed, Batch):
        batch = observed
    else:
        obs = check_finite_array("observed", observed, ndim=3, shape=(None, None, n_out))
        batch = next_step_batch(obs)
    if batch.inputs.shape[2] != n_in or batch.targets.shape[2] != n_out:
        raise ValueError(
            f"observed must give inputs (B, T, {n_in}) and targets (B, T, {n_out}), got "
            f"{batch.inputs.shape} and {batch.targets.shape}"
        )
    dim_w = None
    step_mask = batch.mask
    if mask is not None:
        m = np.asarray(mask)
        if m.shape == (n_out,):
            dim_w = m.astype(np.float64)
        elif m.shape == (batch.B, batch.T):
            step_mask = step_mask * m
        else:
            raise ValueError(
                f"mask must have shape ({n_out},) (observed dims) or ({batch.B}, {batch.T}) "
                f"(time steps), got {m.shape}"
            )
        if not np.all((m == 0) | (m == 1)):
            raise ValueError("mask must contain only 0 and 1")
    return batch, dim_w, step_mask
