"""The base of every recurrent model: what the engines share, written once.

:class:`ModelBase` holds the parts of the model contract (:mod:`seqbook.nn.contract`) that do not
depend on the equations: checkpoints, ``__repr__``, the closed-loop ``generate``, the recognition
loop behind ``infer_initial_state`` / ``regress_pb``, the step-API plumbing (state checks, unit
groups, ``get_units`` / ``set_units``, ``lesioned``) and the batch helpers. An engine
(``_leaky.LeakyNet``, ``_jordan.JordanNet``) adds its forward pass, BPTT and the few hooks named
below (``_forward``/``_loss_core``, ``_recognition_objective``, ``_neutral_c0``, ``step``,
``_new_state``, ``_units_layout``, ``_connectivity``/``_with_connectivity``).
"""

from __future__ import annotations

import numpy as np

from seqbook.io import Checkpointable
from seqbook.nn._checks import check_finite_array, check_int, check_mix, check_weights
from seqbook.nn.batch import Batch, next_step_batch
from seqbook.nn.optim import make_optimizer
from seqbook.nn.state import State

CONST_PREFIX = "const."
FEEDBACK_GRADS = ("exact", "paper")


def _shape_text(shape) -> str:
    return "(" + ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"


class ModelBase(Checkpointable):
    """Base class: ``params``, ``dtype``, ``config`` (constructor arguments) and the shared API.

    Subclasses set ``self.config`` (JSON-serialisable constructor arguments) and
    ``self.config_arrays`` (array-valued constructor arguments such as per-unit ``tau`` or
    connectivity masks), keep every trainable array in ``self.params`` and define
    ``n_in``, ``n_out``, ``n_seq`` and ``c0_units``.
    """

    params: dict[str, np.ndarray]
    dtype: np.dtype
    config: dict
    config_arrays: dict[str, np.ndarray]
    n_seq: int
    n_in: int
    n_out: int
    c0_units: np.ndarray
    #: momentum of ``infer_initial_state(optimizer="sgd")`` (Tani et al. 2008 use 0.9, Eq. 5)
    _recognition_momentum: float | None = None

    # ------------------------------------------------------------------ introduction
    def __repr__(self) -> str:
        skip = {"dtype"}
        cfg = ", ".join(f"{k}={v!r}" for k, v in self.config.items() if k not in skip)
        lines = [f"{type(self).__name__}({cfg}, dtype={np.dtype(self.dtype).name})"]
        tau = np.asarray(getattr(self, "tau", []))
        if tau.size and getattr(self, "integrate", True):  # a discrete layer has no τ
            uniq = np.unique(tau)
            what = (
                f"{uniq[0]:g} (all {tau.size} units)"
                if uniq.size == 1
                else ", ".join(f"{u:g} ×{int((tau == u).sum())}" for u in uniq)
                if uniq.size <= 4
                else f"{tau.min():g} … {tau.max():g} ({tau.size} units)"
            )
            lines.append(f"  tau: {what}")
        shapes = ", ".join(f"{k} {_shape_text(v.shape)}" for k, v in self.params.items())
        n = sum(v.size for v in self.params.values())
        lines.append(f"  params ({n} numbers): {shapes}")
        return "\n".join(lines)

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
        cls.check_checkpoint_class(meta)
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

    def copy(self):
        """An independent copy of the model (same parameters, no shared arrays)."""
        arrays, meta = self.to_checkpoint()
        return type(self).from_checkpoint(arrays, meta)

    def add_sequences(self, n: int = 1) -> np.ndarray:
        """Grow the per-sequence parameters (``c0``, ``rho``) by ``n`` rows for new sequences.

        The new rows start neutral (CTRNN/MTRNN: ``u0`` of the c0 units; Jordan models: logit 0,
        PB 0.5); the old rows, the weights and ``n_seq`` of the checkpoint follow. Train the new
        rows with ``fit(..., trainable={"c0": rows_mask})`` or recognise them. An optimiser
        made before the call keeps per-parameter moments of the old shape: it restarts them for
        a parameter whose shape changed.

        Returns
        -------
        ndarray of int
            The indices of the new sequences (``index`` values for batches and ``initial_state``).
        """
        n = check_int("n", n)
        for key in ("c0", "rho"):
            if key in self.params:
                rows = np.asarray(self._new_rows(key, n), dtype=self.dtype)
                self.params[key] = np.concatenate([self.params[key], rows], axis=0)
        first = self.n_seq
        self.n_seq += n
        self.config["n_seq"] = self.n_seq
        return np.arange(first, self.n_seq)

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

    def _loss_weights(self, batch: Batch, step_mask=None, dims=None):
        """``(step_weight (T, B), dim_weight)`` of the loss from a batch's mask and weights.

        ``dim_weight`` is ``None`` (every output dim counts 1), ``(n_out,)`` (``dims``) or
        ``(T, B, n_out)`` (a batch with step × dim ``weights``).
        """
        sw = batch.mask if step_mask is None else step_mask
        dim_w = dims
        w = batch.weights
        if w is not None:
            if w.ndim == 2:
                sw = sw * w
            else:
                w3 = np.swapaxes(w, 0, 1)
                dim_w = w3 if dims is None else w3 * dims
        sw = sw.T.astype(self.dtype)
        if dim_w is not None:
            dim_w = np.ascontiguousarray(dim_w, dtype=self.dtype)
        return sw, dim_w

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

    def _prep_mix(self, mix, feedback_grad: str):
        """The mix ratio β checked (``None`` when 0 everywhere) and ``feedback_grad`` checked."""
        if feedback_grad not in FEEDBACK_GRADS:
            raise ValueError(
                f"feedback_grad must be one of {list(FEEDBACK_GRADS)}, got {feedback_grad!r}"
            )
        return check_mix(mix, self.n_in, self.n_out, self.dtype)

    # ------------------------------------------------------------------ generation
    def generate(self, x0, steps: int, index=None, **init) -> dict:
        """Closed-loop generation: the prediction is the next input (needs n_in == n_out).

        Parameters
        ----------
        x0 : ndarray, shape (B, n_in)
            First input.
        steps : int
        index : int or array (B,), optional
            Training sequence of each row (its learned initial state / PB).
        **init
            The initial-state keywords of :meth:`forward` (``u_init`` for CTRNN/MTRNN;
            ``c0``, ``pb`` for JordanCTRNN/RNNPB).

        Returns
        -------
        dict
            As :meth:`forward` (CTRNN/MTRNN: ``"u"``, ``"a"``, ``"y"``). The states follow
            ``closed_loop_map().step`` from one step to the next.
        """
        steps = check_int("steps", steps)
        x0 = check_finite_array("x0", x0, ndim=2, shape=(None, self.n_in))
        X = np.zeros((x0.shape[0], steps, self.n_in))
        X[:, 0] = x0
        out = self.forward(X, index=index, mix=1.0, **init)
        keys = self._generate_keys
        return out if keys is None else {k: out[k] for k in keys}

    _generate_keys: tuple[str, ...] | None = None

    # ------------------------------------------------------------------ recognition
    def _recognition_problem(self, observed, mask, closed_loop: bool) -> dict:
        """The frozen-weights loss of a recognition search: data, loss weights and mix β."""
        batch, dim_w, step_w = observed_batch(observed, self.n_in, self.n_out, mask)
        mix = 0.0
        if self.n_in == self.n_out:
            if closed_loop:
                mix = 1.0
            elif dim_w is not None:
                mix = 1.0 - dim_w
        beta = self._prep_mix(mix, "exact")
        sw, dw = self._loss_weights(batch, step_w, dim_w)
        return {
            "B": batch.B,
            "X": self._tb(batch.inputs),
            "Tg": self._tb(batch.targets),
            "step_w": sw,
            "dim_w": dw,
            "beta": beta,
        }

    @staticmethod
    def _search(variables: dict, objective, update, *, iterations: int, path_of=None):
        """The recognition loop: ``iterations`` times (loss, grads) = objective, then update.

        Returns the loss before each update, shape (iterations,), and with ``path_of`` the path
        ``path_of(variables)`` before each update and after the last one, shape
        (iterations + 1, ...).
        """
        hist = np.empty(iterations)
        path = [] if path_of is not None else None
        for it in range(iterations):
            if path is not None:
                path.append(np.array(path_of(variables)))
            loss, grads = objective(variables)
            hist[it] = loss
            update(variables, grads)
        if path is not None:
            path.append(np.array(path_of(variables)))
            path = np.stack(path)
        return hist, path

    def _c0_start(self, B: int, c0_init) -> np.ndarray:
        if c0_init is None:
            return self._neutral_c0(B).astype(self.dtype)
        c0 = check_finite_array("c0_init", c0_init, ndim=2, shape=(B, self.c0_units.size))
        return c0.astype(self.dtype)

    def infer_initial_state(
        self,
        observed,
        mask=None,
        iterations: int = 200,
        lr: float = 0.05,
        closed_loop: bool = False,
        optimizer: str = "adam",
        c0_init=None,
        *,
        return_path: bool = False,
        index=None,
    ):
        """Recognition: fit ``c0`` of each observed sequence with the weights frozen.

        The error of the observed steps is back-propagated to the initial state (Tani 2014,
        Eq. 8; Tani et al. 2008, Eq. 5) and ``c0`` follows it by gradient descent.

        Parameters
        ----------
        observed : Batch or ndarray (B, T, n_out)
            Observed sequences (an array gives the next-step batch ``s[:-1] -> s[1:]``).
        mask : ndarray (n_out,) or (B, T), optional
            Observed output dims (1 = counts) or counted time steps. With a dims mask and
            ``closed_loop=False``, unobserved input dims are fed from the network's own
            prediction (β = 1 there), observed ones from the data.
        iterations : int
        lr : float
        closed_loop : bool
            Feed the own prediction back on every dim (pure generation from ``c0``).
        optimizer : "adam" or "sgd"
            (JordanCTRNN: "sgd" has momentum 0.9, Eq. 5.)
        c0_init : ndarray (B, n_c0), optional
            Start (default: the neutral state — the fixed ``u0`` of those units for
            CTRNN/MTRNN, logit 0 = activation 0.5 for the Jordan models).
        return_path : bool
            Also return the search path.
        index : int or array (B,), optional
            RNNPB only: the training sequences whose learned PB is held while ``c0`` is
            searched (default ``0..B-1``, as in :meth:`forward`).

        Returns
        -------
        c0 : ndarray, shape (B, n_c0)
        history : ndarray, shape (iterations,)
            Loss before each update.
        path : ndarray, shape (iterations + 1, B, n_c0)
            Only with ``return_path=True``: ``c0`` before each update and after the last
            (``path[i]`` gave ``history[i]``; ``path[-1]`` is the result).
        """
        if not self.c0_units.size:
            raise ValueError(self._no_c0_message)
        iterations = check_int("iterations", iterations)
        if index is not None and "rho" not in self.params:
            raise ValueError(
                f"index selects the learned PB held during the search; {type(self).__name__} "
                f"has none (leave index=None)"
            )
        problem = self._recognition_problem(observed, mask, closed_loop)
        variables = {"c0": self._c0_start(problem["B"], c0_init)}
        extra = {}
        if optimizer == "sgd" and self._recognition_momentum is not None:
            extra = {"momentum": self._recognition_momentum}
        opt = make_optimizer(optimizer, lr, **extra)
        objective = self._recognition_objective(problem, fit_c0=True, fit_pb=False, index=index)
        hist, path = self._search(
            variables,
            objective,
            lambda v, g: opt.step(v, g),
            iterations=iterations,
            path_of=(lambda v: v["c0"]) if return_path else None,
        )
        return (variables["c0"], hist, path) if return_path else (variables["c0"], hist)

    _no_c0_message = "this model has no learned initial-state units (c0_units is empty)"

    # ------------------------------------------------------------------ step API plumbing
    def _check_state(self, state, B: int | None = None) -> State:
        """``state`` must be a :class:`State` of this very model (and of batch size ``B``)."""
        if not isinstance(state, State):
            raise TypeError(
                f"state must be a seqbook.nn.State (from {type(self).__name__}.initial_state), "
                f"got {type(state).__name__}"
            )
        if state.model is not self:
            raise ValueError(
                f"state belongs to another model ({state.model_name}); make one with this "
                f"{type(self).__name__}'s initial_state(), or move it with state.for_model(model)"
            )
        if B is not None and state.B != B:
            raise ValueError(f"state holds a batch of {state.B}, but x has {B} rows")
        return state

    def _step_input(self, x, state: State, beta) -> np.ndarray | None:
        """``x`` of one step, shape (B, n_in); ``None`` allowed only when fully closed loop."""
        if x is None:
            if beta is None or not np.all(beta == 1) or state.y is None:
                raise ValueError(
                    f"x is needed (shape ({state.B}, {self.n_in})) unless mix = 1 on every input "
                    f"dim and the state holds a previous prediction"
                )
            return None
        x = check_finite_array("x", x, ndim=2, shape=(None, self.n_in), dtype=self.dtype)
        if x.shape[0] != state.B:
            raise ValueError(
                f"x must have shape ({state.B}, {self.n_in}) (the state's batch), got {x.shape}"
            )
        return x

    def unit_groups(self) -> dict[str, np.ndarray]:
        """Named unit groups: indices into the model's flat unit numbering (see ``units``)."""
        return {k: v.copy() for k, v in self._units_layout()[1].items()}

    def _group(self, group) -> tuple[str, np.ndarray]:
        groups = self._units_layout()[1]
        if isinstance(group, str):
            if group not in groups:
                raise ValueError(
                    f"unknown unit group {group!r} of {type(self).__name__}: expected one of "
                    f"{sorted(groups)}"
                )
            return group, groups[group]
        n = self._units_layout()[0]
        idx = np.asarray(group)
        if (
            idx.dtype.kind not in "iu"
            or idx.ndim != 1
            or (idx.size and (idx.min() < 0 or idx.max() >= n))
        ):
            raise ValueError(
                f"group must be a name in {sorted(groups)} or 1-D unit indices in [0, {n}), "
                f"got {group!r}"
            )
        return "units", idx.astype(int)

    def get_units(self, state: State, group, what: str = "a") -> np.ndarray:
        """Values of a unit group in ``state``: activations (``"a"``) or potentials (``"u"``).

        Returns a copy, shape (B, len(group)).
        """
        state = self._check_state(state)
        _, idx = self._group(group)
        return np.array(self._unit_values(state, what)[:, idx])

    def set_units(self, state: State, group, values, what: str = "a") -> State:
        """Overwrite a unit group in ``state`` (in place; also returned), e.g. to clamp it.

        ``values`` broadcast to (B, len(group)). Setting potentials (``what="u"``) updates the
        activations that follow from them; setting activations leaves the potentials alone
        (the next step reads the activations).
        """
        state = self._check_state(state)
        name, idx = self._group(group)
        v = check_finite_array("values", values, dtype=self.dtype)
        try:
            v = np.broadcast_to(v, (state.B, idx.size))
        except ValueError:
            raise ValueError(
                f"values for group {name!r} must broadcast to ({state.B}, {idx.size}), got "
                f"shape {v.shape}"
            ) from None
        self._write_units(state, idx, v, what)
        return state

    def lesioned(self, cut=()):
        """A copy of the model with connections cut (set to 0 and kept at 0 in training).

        To hold a group constant instead, clamp it with :meth:`set_units` at every step.

        Parameters
        ----------
        cut : list of (src_group, dst_group)
            Remove every connection from a unit of ``src_group`` to a unit of ``dst_group``
            (names of :meth:`unit_groups`, or index arrays). CTRNN/MTRNN: the recurrent
            weights ``W`` (``W_mask``); JordanCTRNN/RNNPB: ``W_H`` (bottom and PB → hidden)
            and ``W_U`` (hidden → bottom), through ``W_H_mask`` / ``W_U_mask``.

        Returns
        -------
        model
            A new model of the same class; its checkpoint keeps the cut.
        """
        C = self._connectivity().copy()
        for pair in cut:
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                raise ValueError(
                    f"cut must be a list of (src_group, dst_group) pairs, got {pair!r}"
                )
            _, src = self._group(pair[0])
            _, dst = self._group(pair[1])
            if not C[np.ix_(dst, src)].any():
                raise ValueError(
                    f"{type(self).__name__} has no connections from {pair[0]!r} to {pair[1]!r} "
                    f"(left to cut)"
                )
            C[np.ix_(dst, src)] = 0.0
        return self._with_connectivity(C)

    def _units_layout(self) -> tuple[int, dict[str, np.ndarray]]:  # pragma: no cover - abstract
        raise NotImplementedError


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


__all__ = ["CONST_PREFIX", "FEEDBACK_GRADS", "ModelBase", "check_weights", "observed_batch"]
