"""Agents: what acts in a world, step by step.

An agent is any object with

``reset(world)``
    called once before the first step with the robot world itself (a tutor plans from it);
``act(t, sensation) -> command``
    the command (B, n_command) for step ``t`` from the sensation (B, n_sense) at ``t``;
``record() -> dict``  (optional)
    arrays (B, ...) to keep for this step (the model's input and prediction, a tutor's labels).

The scripted tutors of :mod:`seqbook.tasks` are agents of this kind. This module adds

* :class:`ModelAgent` — a network with its two adapters, sensation → model input and model
  output → command (``humanoid_agent`` builds the humanoid's: the prediction of the next scaled
  joints becomes the arm joint target), stepped with the model's step API;
* :class:`ControllerAgent` — a :class:`~seqbook.robots.controllers.CTRNNController` (the maze);
* :class:`FunctionAgent` — a plain function of the sensation or of the world;
* :func:`blend` and :func:`switch` — two agents as one: a weighted mixture of their commands
  (developmental tutoring, Tani et al. 2008, §5), or one taking over from the other at a step.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable

import numpy as np

from seqbook._checks import check_finite_array, check_integer
from seqbook.loop.worlds import batch_of
from seqbook.robots import humanoid as hum

__all__ = [
    "Blend",
    "ControllerAgent",
    "FunctionAgent",
    "ModelAgent",
    "PBRegressorAgent",
    "Switch",
    "TutorAgent",
    "arm_targets",
    "blend",
    "humanoid_agent",
    "leaves",
    "switch",
    "tutor_agent",
]


def _arity(fn: Callable) -> int:
    """Number of positional parameters ``fn`` accepts (2 for ``*args``)."""
    try:
        ps = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):  # builtins without a signature
        return 1
    n = 0
    for p in ps:
        if p.kind == p.VAR_POSITIONAL:
            return 2
        if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD) and p.default is p.empty:
            n += 1
    return n


def _identity(x):
    return x


# ---------------------------------------------------------------------------------------------
# a network with its adapters
# ---------------------------------------------------------------------------------------------
class ModelAgent:
    """A recurrent model acting in a world through two adapters.

    Each step: ``x = to_input(sensation)``; ``y, state = model.step(x, state, mix=mix)``;
    ``command = to_command(y)`` (or ``to_command(y, sensation)``). ``y`` is the model's
    prediction of the next step; with ``mix = 0`` the model reads the world's sensation (the
    loop is closed through the world), with ``mix = 1`` on a dim it reads its own prediction
    there instead (imagery; :func:`seqbook.loop.cut_sense` switches dims over during a run).

    Parameters
    ----------
    model
        A ``seqbook.nn`` model with the step API (``initial_state``, ``step``; ``unit_groups``,
        ``get_units``, ``set_units`` for the unit hooks).
    to_input : callable, optional
        ``to_input(sensation (B, n_sense)) -> x (B, n_in)``; default the identity.
    to_command : callable, optional
        ``to_command(y (B, n_out)) -> command`` or ``to_command(y, sensation)``; default the
        identity.
    mix : float or array_like (n_in,)
        Share of the own prediction in the input, per input dim (0 = the world's sensation).
    index, c0, pb, context
        Passed to ``model.initial_state`` (which trained sequence's initial state / PB, or
        explicit values). With ``index=None`` robot ``b`` starts from training sequence ``b``.
    initial : seqbook.nn.State, optional
        Start from this state instead (a copy; e.g. ``agent.state`` of an earlier run, to
        resume or branch it). A state of another model or batch size is refused.
    input_groups : dict of str to indices, optional
        Names of input dims (for ``cut_sense("vision")``); default: the world's sensation groups
        when ``to_input`` is the identity.
    record_states : bool
        Record the activations of all units after each step as ``"units"`` (B, T, n_units),
        indexed by ``model.unit_groups()``, and every array of the model's state as
        ``"state.<name>"`` (e.g. ``state.u``, the potentials of a CTRNN or MTRNN;
        ``state.context`` of a Jordan network).
    name : str

    Examples
    --------
    >>> import numpy as np, seqbook.nn as nn
    >>> from seqbook.robots.humanoid import HumanoidWorld
    >>> from seqbook.loop import run
    >>> net = nn.JordanCTRNN(10, 8, 4, rng=np.random.default_rng(0))
    >>> ep = run(humanoid_agent(net, index=0), HumanoidWorld(2), 5)
    >>> ep.agent["y"].shape, ep.commands.shape
    ((2, 5, 10), (2, 5, 8))
    """

    def __init__(
        self,
        model,
        to_input: Callable | None = None,
        to_command: Callable | None = None,
        *,
        mix=0.0,
        index=None,
        c0=None,
        pb=None,
        context=None,
        initial=None,
        input_groups: dict | None = None,
        record_states: bool = False,
        name: str = "model",
    ):
        for attr in ("initial_state", "step"):
            if not callable(getattr(model, attr, None)):
                raise TypeError(
                    f"model must have the step API (initial_state, step); a "
                    f"{type(model).__name__} has no {attr}()"
                )
        self.model = model
        self.to_input = _identity if to_input is None else to_input
        self.to_command = _identity if to_command is None else to_command
        for nm, fn in (("to_input", self.to_input), ("to_command", self.to_command)):
            if not callable(fn):
                raise TypeError(f"{nm} must be callable, got {type(fn).__name__}")
        self._cmd_args = min(_arity(self.to_command), 2)
        self.n_in = int(model.n_in)
        m = np.asarray(mix, dtype=float)
        if m.ndim == 0:
            m = np.full(self.n_in, float(m))
        m = check_finite_array("mix", m, ndim=1, shape=(self.n_in,))
        if np.any((m < 0) | (m > 1)):
            raise ValueError(f"mix must lie in [0, 1] (per input dim), got {m}")
        self.base_mix = m
        self.init = {"index": index, "c0": c0, "pb": pb, "context": context}
        if initial is not None:
            if not hasattr(initial, "for_model") or not hasattr(initial, "B"):
                raise TypeError(
                    f"initial must be a seqbook.nn.State (from model.initial_state or a "
                    f"recorded run), got {type(initial).__name__}"
                )
            if any(v is not None for v in self.init.values()):
                raise ValueError("give initial (a whole state) or index/c0/pb/context, not both")
        self.initial = initial
        self.input_groups = (
            None
            if input_groups is None
            else {k: np.asarray(v, dtype=int).reshape(-1) for k, v in input_groups.items()}
        )
        self.record_states = bool(record_states)
        self.name = name
        self._world_groups = None
        self.state = None
        self.B = None

    # ------------------------------------------------------------------ the loop
    def reset(self, world) -> None:
        """A fresh model state for the ``B`` robots of ``world`` (or a copy of ``initial``);
        the mix back to ``mix``."""
        self.B = batch_of(world)
        if self.initial is not None:
            st = self.initial
            if st.model is not self.model:
                raise ValueError(
                    f"{self.name}: initial is a state of another model ({st.model_name}); "
                    f"expected a state of this {type(self.model).__name__} (move it with "
                    "state.for_model(model))"
                )
            if st.B != self.B:
                raise ValueError(
                    f"{self.name}: initial holds a batch of {st.B}, the world has B={self.B} robots"
                )
            self.state = st.copy()
        else:
            kw = {k: v for k, v in self.init.items() if v is not None and k != "index"}
            try:
                self.state = self.model.initial_state(self.init["index"], self.B, **kw)
            except ValueError as e:
                hint = (
                    " (with index=None robot b starts from training sequence b; pass index=)"
                    if self.init["index"] is None and "index" in str(e)
                    else ""
                )
                raise ValueError(f"{self.name}: {e}{hint}") from None
        self.mix = self.base_mix.copy()
        self.x = self.y = None

    def attach_env(self, env) -> None:
        """Called by the runner: the world's sensation groups name the input dims when
        ``to_input`` is the identity (so ``cut_sense("vision")`` works without more ado)."""
        ok = self.to_input is _identity and env.n_sense == self.n_in
        self._world_groups = dict(env.sense_groups) if ok else None

    def _mix_arg(self):
        m = self.mix
        return float(m[0]) if np.all(m == m[0]) else m.copy()

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        """One model step on ``to_input(sensation)``; returns ``to_command(y)``."""
        if self.state is None:
            raise RuntimeError(f"{self.name}: reset(world) must be called before act()")
        x = np.asarray(self.to_input(sensation), dtype=float)
        if x.shape != (self.B, self.n_in):
            raise ValueError(
                f"{self.name}: to_input returned shape {x.shape}; the model expects its input "
                f"of shape (B={self.B}, n_in={self.n_in})"
            )
        y, self.state = self.model.step(x, self.state, mix=self._mix_arg())
        self.x, self.y = x, y
        if self._cmd_args >= 2:
            return self.to_command(y, sensation)
        return self.to_command(y)

    def record(self) -> dict:
        out = {"x": self.x, "y": self.y}
        if self.record_states:
            out["units"] = self.get_units("all")
            for k, v in self.state.as_dict().items():
                if v is not None:
                    out[f"state.{k}"] = v
        return out

    # ------------------------------------------------------------------ units (for the hooks)
    def unit_groups(self) -> dict:
        """The model's named unit groups (``model.unit_groups()``)."""
        return self.model.unit_groups()

    def check_group(self, group) -> np.ndarray:
        """Unit indices of ``group`` (a name or indices); an unknown name is a ``ValueError``
        naming the known ones."""
        groups = self.unit_groups()
        if not isinstance(group, str):
            n = len(groups["all"])
            idx = np.asarray(group).reshape(-1)
            if idx.dtype.kind not in "iu" or idx.size == 0 or idx.min() < 0 or idx.max() >= n:
                raise ValueError(
                    f"{self.name}: units must be a group name in {sorted(groups)} or indices in "
                    f"[0, {n}), got {group!r}"
                )
            return idx.astype(int)
        if group not in groups:
            raise ValueError(
                f"{self.name}: {type(self.model).__name__} has no unit group {group!r}; "
                f"its groups are {sorted(groups)}"
            )
        return np.asarray(groups[group])

    def get_units(self, group, what: str = "a") -> np.ndarray:
        """Activations (``what="a"``) or potentials (``"u"``) of ``group`` now, (B, n_group)."""
        g = group if isinstance(group, str) else self.check_group(group)
        if isinstance(group, str):
            self.check_group(group)
        return np.array(self.model.get_units(self.state, g, what=what))

    def set_units(self, group, values, what: str = "a") -> None:
        """Overwrite the units of ``group`` in the state carried into the next step."""
        g = group if isinstance(group, str) else self.check_group(group)
        if isinstance(group, str):
            self.check_group(group)
        self.state = self.model.set_units(self.state, g, values, what=what)

    def input_dims(self, dims) -> np.ndarray:
        """Input dim indices from indices or a group name (``input_groups`` or the world's)."""
        if isinstance(dims, str):
            groups = self.input_groups or self._world_groups or {}
            if dims not in groups:
                raise ValueError(
                    f"{self.name}: no input group {dims!r}; known: {sorted(groups)} (pass "
                    "input_groups= to the agent, or the dims as indices)"
                )
            return np.asarray(groups[dims], dtype=int)
        idx = np.asarray(dims).reshape(-1)
        if idx.dtype.kind == "b":
            if idx.shape != (self.n_in,):
                raise ValueError(f"a boolean dims mask must have shape ({self.n_in},)")
            return np.flatnonzero(idx)
        if idx.dtype.kind not in "iu" or idx.size == 0:
            raise ValueError(
                f"dims must be input indices, a bool mask or a group name, got {dims!r}"
            )
        if idx.min() < 0 or idx.max() >= self.n_in:
            raise ValueError(
                f"{self.name}: input dims must lie in [0, {self.n_in}), got {idx.tolist()}"
            )
        return idx.astype(int)

    def replace_model(self, model) -> None:
        """Continue with another model of the same layout (a lesioned copy) from the current
        state (``state.for_model(model)``)."""
        self.state = None if self.state is None else self.state.for_model(model)
        self.model = model

    def __repr__(self) -> str:
        return f"ModelAgent({type(self.model).__name__}, n_in={self.n_in}, mix={self._mix_repr()})"

    def _mix_repr(self) -> str:
        m = self.base_mix
        return f"{m[0]:g}" if np.all(m == m[0]) else np.array2string(m, precision=2)


class PBRegressorAgent:
    """An RNNPB that recognises its intention while it acts: an
    :class:`~seqbook.nn.OnlinePBRegressor` as an agent (Tani 2014, §III-A).

    Each step: ``x = to_input(sensation)``; ``pb, y = regressor.step(x)`` (the PB regressed over
    the recent window, then the prediction of the next step made with it); ``command =
    to_command(y)``. Records ``x``, ``y`` and ``pb`` (B, n_pb).

    Parameters
    ----------
    regressor : OnlinePBRegressor
    to_input, to_command : callable, optional
        As for :class:`ModelAgent`.
    name : str
    """

    def __init__(self, regressor, to_input=None, to_command=None, *, name: str = "pb regressor"):
        if not (callable(getattr(regressor, "step", None)) and hasattr(regressor, "model")):
            raise TypeError(
                f"regressor must be an OnlinePBRegressor, got {type(regressor).__name__}"
            )
        self.regressor, self.name = regressor, name
        self.model = regressor.model
        self.n_in = int(self.model.n_in)
        self.to_input = _identity if to_input is None else to_input
        self.to_command = _identity if to_command is None else to_command
        self._cmd_args = min(_arity(self.to_command), 2)

    def reset(self, world) -> None:
        self.B = batch_of(world)
        self.regressor.reset()
        self.x = self.y = self.pb = None

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        x = np.asarray(self.to_input(sensation), dtype=float)
        if x.shape != (self.B, self.n_in):
            raise ValueError(
                f"{self.name}: to_input returned shape {x.shape}; the model expects its input "
                f"of shape (B={self.B}, n_in={self.n_in})"
            )
        self.pb, y = self.regressor.step(x)
        self.x, self.y = x, y
        return self.to_command(y, sensation) if self._cmd_args >= 2 else self.to_command(y)

    def record(self) -> dict:
        return {"x": self.x, "y": self.y, "pb": self.pb}

    def __repr__(self) -> str:
        r = self.regressor
        return f"PBRegressorAgent(window={r.window}, passes={r.passes}, lr={r.lr})"


def arm_targets(s, *, clip: bool = True) -> np.ndarray:
    """Scaled arm joints (B, 8) in [0, 1] → arm joint targets [rad] (``ARM_LIMITS``).

    Parameters
    ----------
    s : array_like, shape (B, 8)
        Scaled arm joints (e.g. the arm part of a network's predicted sensation).
    clip : bool
        Clip to the joint limits (a linear readout may overshoot them); with ``clip=False`` the
        world refuses a target beyond a limit, naming the joint.

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.robots.humanoid import HOME, scale_joints
    >>> s = scale_joints(np.r_[0.0, 0.0, HOME])[None, 2:]
    >>> bool(np.allclose(arm_targets(s), HOME))
    True
    """
    s = np.asarray(s, dtype=float)
    lo, hi = hum.ARM_LIMITS[:, 0], hum.ARM_LIMITS[:, 1]
    q = lo + s * (hi - lo)
    return np.clip(q, lo, hi) if clip else q


def humanoid_agent(model, *, sense: str = "joints", clip: bool = True, **kwargs):
    """A :class:`ModelAgent` for the humanoid: the model predicts the next sensation and its arm
    part, unscaled, is the arm joint target: the predicted joint angles drive the robot's
    position controllers (Tani, Nishimoto & Paine 2008, §3.1–3.2).

    Parameters
    ----------
    model
        A model whose input and output are the world's sensation (``n_in = n_out`` = 10 for
        ``sense="joints"``, 11 for ``sense="ball"``), or an ``OnlinePBRegressor`` of such an
        RNNPB (then a :class:`PBRegressorAgent` is returned).
    sense : {"joints", "ball"}
        The world's sensation (see :class:`seqbook.loop.HumanoidEnv`): the arm joints are the
        last 8 dims in both.
    clip : bool
        See :func:`arm_targets`.
    **kwargs
        For :class:`ModelAgent` (``mix``, ``index``, ``c0``, ``pb``, ``record_states``, ...).
    """
    n = {"joints": 10, "ball": 11}.get(sense)
    if n is None:
        raise ValueError(f"sense must be 'joints' or 'ball', got {sense!r}")
    regressor = None
    if not callable(getattr(model, "initial_state", None)) and hasattr(model, "model"):
        regressor, model = model, model.model  # an OnlinePBRegressor
    if int(model.n_in) != n or int(getattr(model, "n_out", n)) != n:
        raise ValueError(
            f"sense={sense!r} needs a model with {n} inputs and outputs, got n_in={model.n_in}, "
            f"n_out={getattr(model, 'n_out', '?')}"
        )
    head = n - 8

    def to_command(y):
        return arm_targets(np.asarray(y)[:, head:], clip=clip)

    if regressor is not None:
        return PBRegressorAgent(regressor, None, to_command, **kwargs)
    groups = {"vision" if sense == "joints" else "ball": np.arange(head), "arm": np.arange(head, n)}
    kwargs.setdefault("input_groups", groups)
    return ModelAgent(model, None, to_command, **kwargs)


# ---------------------------------------------------------------------------------------------
# the scripted tutor
# ---------------------------------------------------------------------------------------------
class TutorAgent:
    """The humanoid's scripted tutor (:class:`seqbook.tasks.tutor.TutorPolicy`) as an agent that
    also records what it planned: ``targets`` (B, 8) its joint targets (in a blend: its part),
    ``label`` (the primitive executed, an index into ``label_names``; for analysis only),
    ``cart`` (B, 2, 3) the Cartesian hand command, ``ik_error`` (B,) and ``done`` (B,).

    A ``TutorPolicy`` is an agent by itself; this wrapper adds the records. Make both the agent
    and its world with :func:`tutor_agent`.
    """

    def __init__(self, policy, *, name: str = "tutor"):
        from seqbook.tasks.tutor import TutorPolicy

        if not isinstance(policy, TutorPolicy):
            raise TypeError(f"policy must be a TutorPolicy, got {type(policy).__name__}")
        self.policy, self.name = policy, name
        self.label_names = policy.plan.label_names

    def reset(self, world) -> None:
        self.policy.reset(world)

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        self.targets = self.policy.act(t, sensation)
        return self.targets

    def record(self) -> dict:
        p = self.policy
        return {
            "targets": self.targets,
            "label": p.label,
            "cart": p.cart,
            "ik_error": p.ik_error,
            "done": p.done,
        }

    def __repr__(self) -> str:
        return f"TutorAgent({self.policy!r})"


def tutor_agent(task, n: int, rng: np.random.Generator, *, ik_iter: int = 30, **variation):
    """A scripted tutor for ``n`` demonstrations of ``task`` and the world it was planned for.

    ``run(agent, world, T)`` with ``T = agent.policy.plan.T`` gives exactly
    ``seqbook.tasks.tutor.demonstrations(task, n, rng, **variation)`` for the same ``rng``
    state: ``episode.sensation[:, :T]`` is ``demos.sense``, ``episode.commands`` is
    ``demos.targets``, the events, labels, hands and object positions agree bit for bit.

    Parameters
    ----------
    task : str or list
        A key of ``seqbook.tasks.tutor.TASKS`` or a list of primitives.
    n : int
    rng : numpy.random.Generator
    ik_iter : int
    **variation
        ``obj``, ``object_xy``, ``object_sigma``, ``timing``, ``noise``, ``gain``,
        ``world_params`` (see ``plan_demonstrations``).

    Returns
    -------
    agent : TutorAgent
    world : HumanoidWorld

    Examples
    --------
    >>> from seqbook.config import rng
    >>> from seqbook.loop import run
    >>> agent, world = tutor_agent("lift", 2, rng(0))
    >>> ep = run(agent, world, agent.policy.plan.T)
    >>> ep.final["held"].tolist(), ep.count("grasp").tolist()
    ([True, True], [1, 1])
    """
    from seqbook.tasks.tutor import TutorPolicy, plan_demonstrations

    plan = plan_demonstrations(task, n, rng, **variation)
    return TutorAgent(TutorPolicy(plan, ik_iter=ik_iter)), plan.make_world()


# ---------------------------------------------------------------------------------------------
# controllers and functions
# ---------------------------------------------------------------------------------------------
class ControllerAgent:
    """A :class:`~seqbook.robots.controllers.CTRNNController` (B networks) driving B maze robots.

    ``reset`` calls ``controller.reset()``; ``act(t, s)`` is ``controller(s)``; ``record`` keeps
    the potentials ``u`` (B, N) after the step. The unit hooks reach the controller's neurons
    by its groups (``"all"`` and those of its layout, e.g. ``bottleneck_layout()``'s
    ``"lower"``, ``"bottleneck"``, ``"upper"``, ``"task"``) or by indices: :func:`~seqbook.loop.clamp`
    uses ``CTRNNController.clamp`` (held inside each Euler step), :func:`~seqbook.loop.lesion`
    ``CTRNNController.lesioned`` (``"sensors"`` / ``"motors"`` as source / destination too),
    :func:`~seqbook.loop.noise` the potentials.
    """

    def __init__(self, controller, *, name: str = "controller", record_units: bool = True):
        if not callable(controller) or not hasattr(controller, "reset"):
            raise TypeError(
                f"controller must be a CTRNNController (callable with reset()), got "
                f"{type(controller).__name__}"
            )
        self.controller = controller
        self.name = name
        self.record_units = bool(record_units)

    def reset(self, world) -> None:
        B = batch_of(world)
        if self.controller.batch != B:
            raise ValueError(
                f"{self.name}: the controller holds {self.controller.batch} networks but the "
                f"world has B={B} robots"
            )
        self.controller.reset()
        self.B = B

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        return self.controller(sensation)

    def record(self) -> dict:
        return {"u": self.controller.u.copy()} if self.record_units else {}

    def unit_groups(self) -> dict:
        """The controller's named neuron groups (``"all"`` included)."""
        groups = getattr(self.controller, "groups", None)
        if isinstance(groups, dict):
            return groups
        return {"all": np.arange(self.controller.u.shape[1])}

    def check_group(self, group) -> np.ndarray:
        """Neuron indices of ``group`` (a name or indices); unknown names are refused."""
        groups = self.unit_groups()
        if isinstance(group, str):
            if group not in groups:
                raise ValueError(
                    f"{self.name}: the controller has no unit group {group!r}; its groups are "
                    f"{sorted(groups)} (or pass unit indices)"
                )
            return np.asarray(groups[group])
        idx = np.asarray(group).reshape(-1)
        N = self.controller.u.shape[1]
        if idx.dtype.kind not in "iu" or idx.size == 0 or idx.min() < 0 or idx.max() >= N:
            raise ValueError(f"{self.name}: units must be indices in [0, {N}), got {group!r}")
        return idx.astype(int)

    def get_units(self, group, what: str = "u") -> np.ndarray:
        """Potentials (``what="u"``) or activations (``"a"``) of a group now, (B, g)."""
        idx = self.check_group(group)
        if what not in ("u", "a"):
            raise ValueError(f"what must be 'u' or 'a', got {what!r}")
        u = self.controller.u[:, idx]
        return u.copy() if what == "u" else 0.5 * (1.0 + np.tanh(0.5 * u))

    def set_units(self, group, values, what: str = "u") -> None:
        """Overwrite a group's potentials (or activations) now."""
        idx = self.check_group(group)
        v = np.broadcast_to(np.asarray(values, dtype=float), (self.B, idx.size))
        if what == "a":
            if np.any((v <= 0) | (v >= 1)):
                raise ValueError("activations to set must lie in (0, 1)")
            v = np.log(v / (1.0 - v))
        elif what != "u":
            raise ValueError(f"what must be 'u' or 'a', got {what!r}")
        self.controller.u[:, idx] = v

    def clamp_units(self, group, values, what: str = "a") -> None:
        """Hold a group inside the controller's own step (``CTRNNController.clamp``): the
        clamped values replace the potentials after every Euler step, before the motors read
        them."""
        idx = self.check_group(group)
        self.controller.clamp(idx if not isinstance(group, str) else group, values, what=what)

    def unclamp_units(self, group) -> None:
        self.controller.unclamp(group if isinstance(group, str) else self.check_group(group))

    def lesion(self, cut) -> None:
        """Continue with ``controller.lesioned(cut)`` (same potentials and clamps)."""
        self.controller = self.controller.lesioned(cut=cut)

    def __repr__(self) -> str:
        c = self.controller
        return f"ControllerAgent(B={c.batch}, N={c.u.shape[1]})"


class FunctionAgent:
    """A function as an agent.

    Parameters
    ----------
    fn : callable
        ``fn(sensation) -> command`` (``reads="sensation"``) or ``fn(world) -> command``
        (``reads="world"``, e.g. the scripted controllers of ``robots.mobile_objects.tutor``).
    reads : {"sensation", "world"}
    batched : bool
        False for a function of one robot (a command of shape (n_command,)); the agent adds
        the batch axis (the world must have B = 1).
    reset : callable, optional
        ``reset(world)`` before the first step.
    name : str
    """

    def __init__(
        self,
        fn: Callable,
        *,
        reads: str = "sensation",
        batched: bool = True,
        reset: Callable | None = None,
        name: str = "function",
    ):
        if not callable(fn):
            raise TypeError(f"fn must be callable, got {type(fn).__name__}")
        if reads not in ("sensation", "world"):
            raise ValueError(f"reads must be 'sensation' or 'world', got {reads!r}")
        self.fn, self.reads, self.batched, self._reset, self.name = fn, reads, batched, reset, name

    def reset(self, world) -> None:
        self.world = world
        if not self.batched and batch_of(world) != 1:
            raise ValueError(f"{self.name}: an unbatched function needs a world with B = 1")
        if self._reset is not None:
            self._reset(world)

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        arg = self.world if self.reads == "world" else (sensation if self.batched else sensation[0])
        c = self.fn(arg)
        return c if self.batched else np.asarray(c, dtype=float)[None]

    def __repr__(self) -> str:
        return f"FunctionAgent({getattr(self.fn, '__name__', self.fn)!r}, reads={self.reads!r})"


# ---------------------------------------------------------------------------------------------
# two agents as one
# ---------------------------------------------------------------------------------------------
def _as_weight(weight):
    """A function ``t -> w`` (float or (B,) array in [0, 1]) from a number, array or callable."""
    if callable(weight):
        return weight, "schedule"
    w = np.asarray(weight, dtype=float)
    if not np.all(np.isfinite(w)) or np.any((w < 0) | (w > 1)):
        raise ValueError(f"weight must lie in [0, 1], got {weight!r}")
    if w.ndim == 0:
        return (lambda t: float(w)), f"{float(w):g}"
    if w.ndim in (1, 2):

        def at(t):
            if t >= w.shape[0]:
                raise ValueError(
                    f"the weight schedule has {w.shape[0]} steps; step {t} has no weight"
                )
            return w[t]

        return at, f"schedule of {w.shape[0]} steps"
    raise ValueError(f"weight must be a number, (n_steps,) or (n_steps, B), got shape {w.shape}")


class Blend:
    """Two agents acting together: ``command = (1 - w_t) command_a + w_t command_b``.

    Both agents see every sensation and keep their own state (a network keeps predicting while
    the tutor corrects it: the developmental tutoring of Tani, Nishimoto & Paine 2008, §5).
    ``w_t`` comes from ``weight``: a number in [0, 1], an array of shape (n_steps,) or
    (n_steps, B), or a function ``weight(t)`` giving a number or a (B,) array.
    """

    def __init__(self, a, b, weight):
        for nm, ag in (("a", a), ("b", b)):
            if not (callable(getattr(ag, "act", None)) and callable(getattr(ag, "reset", None))):
                raise TypeError(f"agent {nm} must have reset(world) and act(t, sensation)")
        self.a, self.b = a, b
        self.weight, self._wdesc = _as_weight(weight)

    def parts(self) -> tuple:
        return (self.a, self.b)

    def reset(self, world) -> None:
        self.a.reset(world)
        self.b.reset(world)
        self.B = batch_of(world)

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        ca = np.asarray(self.a.act(t, sensation), dtype=float)
        cb = np.asarray(self.b.act(t, sensation), dtype=float)
        if ca.shape != cb.shape:
            raise ValueError(
                f"blend: agent a returned a command of shape {ca.shape}, agent b {cb.shape}; "
                "both must give the world's command shape"
            )
        w = np.asarray(self.weight(t), dtype=float)
        if w.ndim == 1:
            if w.shape != (self.B,):
                raise ValueError(f"blend weight at step {t} must be a number or ({self.B},)")
            w = w[:, None]
        if not np.all(np.isfinite(w)) or np.any((w < 0) | (w > 1)):
            raise ValueError(f"blend weight at step {t} must lie in [0, 1], got {w.ravel()}")
        self.w = np.broadcast_to(w, (self.B, 1))[:, 0].copy()
        return (1.0 - w) * ca + w * cb

    def record(self) -> dict:
        out = {"weight": self.w}
        for p, ag in (("a.", self.a), ("b.", self.b)):
            if hasattr(ag, "record"):
                out.update({p + k: v for k, v in ag.record().items()})
        return out

    def __repr__(self) -> str:
        return f"Blend({self.a!r}, {self.b!r}, weight={self._wdesc})"


class Switch:
    """Agent ``a`` until ``at_step``, then agent ``b``.

    With ``reset_b=False`` (default) both agents act from step 0 on the same sensations (so a
    network taking over has followed the movement so far) and only the command switches; with
    ``reset_b=True`` agent ``b`` is reset with the world as it is at ``at_step`` and counts its
    steps from there (a tutor taking over plans from the current scene). Agent ``a`` stops
    acting after the switch.
    """

    def __init__(self, a, b, at_step: int, *, reset_b: bool = False):
        for nm, ag in (("a", a), ("b", b)):
            if not (callable(getattr(ag, "act", None)) and callable(getattr(ag, "reset", None))):
                raise TypeError(f"agent {nm} must have reset(world) and act(t, sensation)")
        self.a, self.b = a, b
        self.at_step = check_integer("at_step", at_step, minimum=0)
        self.reset_b = bool(reset_b)

    def parts(self) -> tuple:
        return (self.a, self.b)

    def reset(self, world) -> None:
        self.world = world
        self.a.reset(world)
        if not self.reset_b:
            self.b.reset(world)
        self._acted = ()

    def act(self, t: int, sensation: np.ndarray) -> np.ndarray:
        if t < self.at_step:
            cmd = self.a.act(t, sensation)
            if not self.reset_b:
                self.b.act(t, sensation)
                self._acted = (("a.", self.a), ("b.", self.b))
            else:
                self._acted = (("a.", self.a),)
            return cmd
        if self.reset_b:
            if t == self.at_step:
                self.b.reset(self.world)
            self._acted = (("b.", self.b),)
            return self.b.act(t - self.at_step, sensation)
        self._acted = (("b.", self.b),)
        return self.b.act(t, sensation)

    def record(self) -> dict:
        out = {}
        for p, ag in self._acted:
            if hasattr(ag, "record"):
                out.update({p + k: v for k, v in ag.record().items()})
        return out

    def __repr__(self) -> str:
        return f"Switch({self.a!r}, {self.b!r}, at_step={self.at_step})"


def blend(a, b, weight) -> Blend:
    """``(1 - w) a + w b`` on the commands; ``weight`` a number, a per-step array or a
    function of the step (see :class:`Blend`).

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.robots.humanoid import HOME, HumanoidWorld
    >>> from seqbook.loop import run
    >>> still = FunctionAgent(lambda s: np.tile(HOME, (len(s), 1)))
    >>> up = FunctionAgent(lambda s: np.tile(HOME + [0.4, 0, 0, 0] * 2, (len(s), 1)))
    >>> ep = run(blend(still, up, 0.25), HumanoidWorld(1), 3)
    >>> float(ep.commands[0, 0, 0] - HOME[0])  # a quarter of the way up
    0.1
    """
    return Blend(a, b, weight)


def switch(a, b, at_step: int, *, reset_b: bool = False) -> Switch:
    """Agent ``a`` for steps ``< at_step``, then ``b`` (see :class:`Switch`).

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.config import rng
    >>> from seqbook.robots.humanoid import HOME
    >>> from seqbook.loop import lifted, run, tutor_agent
    >>> wait = FunctionAgent(lambda s: np.tile(HOME, (len(s), 1)))
    >>> tutor, world = tutor_agent("lift", 1, rng(0))
    >>> ep = run(switch(wait, tutor, 5, reset_b=True), world, 5 + tutor.policy.plan.T)
    >>> lifted(ep).tolist()  # the tutor took over after 5 steps of waiting and lifted the box
    [True]
    """
    return Switch(a, b, at_step, reset_b=reset_b)


def leaves(agent) -> list:
    """The agents inside ``agent`` (itself, or the parts of blends and switches), in order."""
    parts = getattr(agent, "parts", None)
    if callable(parts):
        return [leaf for p in parts() for leaf in leaves(p)]
    return [agent]
