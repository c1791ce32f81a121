"""Hooks: interventions of the experimenter during a run of :func:`seqbook.loop.run`.

A hook is an object with any of these methods (the base class :class:`Hook` gives no-ops); the
runner calls them in this order at every step ``t``:

1. ``before_step(t, env, agent)`` — before the world is sensed: move the object, put a robot
   somewhere else, change the agent (lesion, sense cut), clamp or perturb units of the state
   the agent carries into step ``t``;
2. ``sensation(t, s) -> s`` — change what the agent senses (the world is not changed);
3. ``after_act(t, env, agent)`` — after the agent's step, on the state it carries into
   ``t + 1`` (a clamp holds the state the episode records);
4. ``command(t, c) -> c`` — change the command before the world executes it.

``start(env, agent)`` runs once after the agent's reset (checks: an unknown unit group, a world
without the perturbation asked for — a ``ValueError`` before the first step), ``end(env,
agent)`` once after the last step (a lesion or a controller's clamp is undone there, so the
agent is unchanged for the next run). ``record()`` returns per-step arrays (B, ...) kept in
``Episode.hooks``.

The hooks here:

========================  ==================================================================
:func:`perturb`            call ``fn(world)`` at given steps (any perturbation)
:func:`displace_object`    ``HumanoidWorld.displace_object`` at a step (the object is nudged)
:func:`displace_ball`      ``HumanoidWorld.displace_ball`` at a step (Tani 2014, Fig. 4)
:func:`set_pose`           put maze robots at new poses at a step
:func:`clamp`              hold a group of units at given values (or at the values they have)
:func:`noise`              add Gaussian noise to a group of units (explicit ``rng``)
:func:`lesion`             cut the connections between groups of units (and fix a group)
:func:`cut_sense`          feed the model its own prediction on some input dims (mix = 1):
                           imagery, pantomime (Tani, Nishimoto & Paine 2008, §5)
:func:`sensor_noise`       add Gaussian noise to the sensation
:func:`replace_sense`      the agent senses given values on some dims: held fixed, or a record
                           replayed step by step (e.g. a teaching run's vision)
========================  ==================================================================

The unit hooks work on :class:`~seqbook.loop.ModelAgent` (through the model's ``unit_groups``,
``get_units``, ``set_units``, ``lesioned``) and on :class:`~seqbook.loop.ControllerAgent`
(a :class:`~seqbook.robots.controllers.CTRNNController`'s potentials and connections).

A hook of your own subclasses :class:`Hook` and overrides what it needs; here one that records
the distance between the humanoid's hands at every step:

>>> import numpy as np
>>> from seqbook.config import rng
>>> from seqbook.loop import run, tutor_agent
>>> class HandGap(Hook):
...     name = "gap"
...     def after_act(self, t, env, agent):
...         hands = env.world.hands  # (B, 2, 3), before the world executes step t
...         self.gap = np.linalg.norm(hands[:, 0] - hands[:, 1], axis=-1)
...     def record(self):
...         return {"metres": self.gap}
>>> agent, world = tutor_agent("lift", 2, rng(0))
>>> ep = run(agent, world, agent.policy.plan.T, hooks=[HandGap()])
>>> ep.hooks["gap.metres"].shape == (2, agent.policy.plan.T)
True
>>> bool(ep.hooks["gap.metres"][:, -1].max() < 0.12)  # at the end the hands hold the box
True
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from seqbook._checks import check_finite_array, check_generator, check_integer
from seqbook.loop.agents import leaves

__all__ = [
    "Hook",
    "clamp",
    "cut_sense",
    "displace_ball",
    "displace_object",
    "lesion",
    "noise",
    "perturb",
    "sensor_noise",
    "set_pose",
]


class Hook:
    """Base class of the hooks: every method is a no-op (see the module docstring)."""

    name = "hook"

    def start(self, env, agent) -> None:
        pass

    def before_step(self, t: int, env, agent) -> None:
        pass

    def sensation(self, t: int, s: np.ndarray) -> np.ndarray:
        return s

    def after_act(self, t: int, env, agent) -> None:
        pass

    def command(self, t: int, c: np.ndarray) -> np.ndarray:
        return c

    def end(self, env, agent) -> None:
        pass

    def record(self) -> dict:
        return {}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name})"


def _steps(name: str, at) -> frozenset:
    """A set of step indices from an int or an iterable of ints."""
    if isinstance(at, (int, np.integer)) and not isinstance(at, bool):
        return frozenset([check_integer(name, at, minimum=0)])
    try:
        items = list(at)
    except TypeError:
        raise TypeError(f"{name} must be a step (int) or a list of steps, got {at!r}") from None
    if not items:
        raise ValueError(f"{name} must name at least one step")
    return frozenset(check_integer(name, s, minimum=0) for s in items)


def _window(start, stop) -> tuple[int, int | None]:
    start = check_integer("start", start, minimum=0)
    if stop is not None:
        stop = check_integer("stop", stop, minimum=start + 1)
    return start, stop


def _in(t: int, start: int, stop: int | None) -> bool:
    return t >= start and (stop is None or t < stop)


def _target(agent, want: str, capability: str, who):
    """The leaf agent a hook acts on: ``who`` (an agent or its name) or the only capable one."""
    found = [a for a in leaves(agent) if callable(getattr(a, capability, None))]
    if who is not None:
        for a in found:
            if a is who or getattr(a, "name", None) == who:
                return a
        names = [getattr(a, "name", type(a).__name__) for a in found]
        raise ValueError(f"{want}: agent {who!r} is not among the agents with units: {names}")
    if not found:
        raise ValueError(
            f"{want} needs an agent with units (a ModelAgent or ControllerAgent); the run's agent "
            f"is {agent!r}"
        )
    if len(found) > 1:
        names = [getattr(a, "name", type(a).__name__) for a in found]
        raise ValueError(f"{want}: several agents have units ({names}); pass agent=")
    return found[0]


# ---------------------------------------------------------------------------------------------
# the world
# ---------------------------------------------------------------------------------------------
class _Perturb(Hook):
    def __init__(self, at_step, fn: Callable, name: str, needs: str | None = None):
        if not callable(fn):
            raise TypeError(f"fn must be callable (fn(world)), got {type(fn).__name__}")
        self.at = _steps("at_step", at_step)
        self.fn, self.name, self.needs = fn, name, needs

    def start(self, env, agent) -> None:
        if self.needs is not None and not callable(getattr(env.world, self.needs, None)):
            raise ValueError(
                f"{self.name}: a {type(env.world).__name__} has no {self.needs}(); this "
                "perturbation is for the humanoid world"
            )

    def before_step(self, t: int, env, agent) -> None:
        if t in self.at:
            self.fn(env.world)


def perturb(at_step, fn: Callable, *, name: str = "perturb") -> Hook:
    """Call ``fn(world)`` before the world is sensed at ``at_step`` (an int or several).

    Parameters
    ----------
    at_step : int or iterable of int
    fn : callable
        ``fn(world)`` with the robot world itself (``HumanoidWorld``, ``ObjectsWorld``, ...).

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.robots.humanoid import HOME, HumanoidWorld
    >>> from seqbook.loop import FunctionAgent, run
    >>> still = FunctionAgent(lambda s: np.tile(HOME, (len(s), 1)))
    >>> hook = perturb(2, lambda w: w.displace_object([0.0, 0.05]))
    >>> ep = run(still, HumanoidWorld(1), 4, hooks=[hook])
    >>> np.round(ep.world["obj_pos"][0, :, 1] - ep.world["obj_pos"][0, 0, 1], 3).tolist()
    [0.0, 0.0, 0.05, 0.05, 0.05]
    """
    return _Perturb(at_step, fn, name)


def displace_object(at_step, offset=None, *, to=None, velocity=None, worlds=None) -> Hook:
    """Move the humanoid's object at ``at_step`` (``HumanoidWorld.displace_object``).

    Parameters are those of :meth:`seqbook.robots.humanoid.HumanoidWorld.displace_object`:
    ``offset`` (dx, dy) or ``to`` (x, y) [m], ``velocity`` (a ball), ``worlds`` (which rows).
    """

    def fn(world):
        world.displace_object(offset, to=to, velocity=velocity, worlds=worlds)

    return _Perturb(at_step, fn, "displace_object", needs="displace_object")


def displace_ball(at_step, offset=None, *, to=None, velocity=None, worlds=None) -> Hook:
    """Nudge the ball at ``at_step`` (``HumanoidWorld.displace_ball``; Tani 2014, §III-A)."""

    def fn(world):
        world.displace_ball(offset, to=to, velocity=velocity, worlds=worlds)

    return _Perturb(at_step, fn, "displace_ball", needs="displace_ball")


class _SetPose(Hook):
    name = "set_pose"

    def __init__(self, at_step, poses, rows):
        self.at = _steps("at_step", at_step)
        self.poses = check_finite_array("poses", poses, shape=(..., 3))
        self.rows = rows

    def start(self, env, agent) -> None:
        if not callable(getattr(env, "set_poses", None)):
            raise ValueError(f"set_pose is for the maze; the run's world is {env!r}")

    def before_step(self, t: int, env, agent) -> None:
        if t in self.at:
            env.set_poses(self.poses, self.rows)


def set_pose(at_step, poses, *, rows=None) -> Hook:
    """Put maze robots ``rows`` (default all) at ``poses`` (x, y, theta), at rest, at ``at_step``.

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.robots.mobile_batch import BatchMaze
    >>> from seqbook.loop import FunctionAgent, MazeEnv, run
    >>> env = MazeEnv(BatchMaze())
    >>> home = env.poses[0]
    >>> stop = FunctionAgent(lambda s: np.zeros((len(s), 2)))
    >>> ep = run(stop, env, 3, hooks=[set_pose(1, home + [0.0, 0.1, 0.0])])
    >>> np.round(ep.world["pose"][0, :, 1] - home[1], 3).tolist()  # moved before step 1
    [0.0, 0.1, 0.1, 0.1]
    """
    return _SetPose(at_step, poses, rows)


# ---------------------------------------------------------------------------------------------
# units
# ---------------------------------------------------------------------------------------------
class _Clamp(Hook):
    name = "clamp"

    def __init__(self, group, values, *, start, stop, what, agent):
        self.group, self.what, self.who = group, what, agent
        self.start_, self.stop = _window(start, stop)
        self.values = None if values is None else check_finite_array("values", values)
        if what not in ("a", "u"):
            raise ValueError(f"what must be 'a' (activations) or 'u' (potentials), got {what!r}")

    def start(self, env, agent) -> None:
        self.agent = _target(agent, f"clamp({self.group!r})", "set_units", self.who)
        idx = self.agent.check_group(self.group)
        self._inside = callable(getattr(self.agent, "clamp_units", None))
        self._clamped = False
        self.held = None
        if self.values is not None:
            try:
                self.held = np.broadcast_to(self.values, (env.B, len(idx))).copy()
            except ValueError:
                raise ValueError(
                    f"clamp({self.group!r}): values of shape {self.values.shape} do not broadcast "
                    f"to the group's (B={env.B}, {len(idx)} units)"
                ) from None

    def _hold(self) -> None:
        if self.held is None:  # fix the group at the values it has when the clamp starts
            self.held = self.agent.get_units(self.group, what=self.what)
        if self._inside:
            # a controller holds the group inside its own step, until released
            self.agent.clamp_units(self.group, self.held, what=self.what)
            self._clamped = True
        else:
            self.agent.set_units(self.group, self.held, what=self.what)

    def _release(self) -> None:
        if self._inside and self._clamped:
            self.agent.unclamp_units(self.group)
            self._clamped = False

    def before_step(self, t: int, env, agent) -> None:
        if _in(t, self.start_, self.stop) and (t == self.start_ or not self._inside):
            self._hold()

    def after_act(self, t: int, env, agent) -> None:
        if _in(t + 1, self.start_, self.stop):
            self._hold()
        elif self.stop is not None and t + 1 == self.stop:
            self._release()

    def end(self, env, agent) -> None:
        if self._inside and self._clamped:
            self._release()


def clamp(
    group, values=None, *, start: int = 0, stop: int | None = None, what: str = "a", agent=None
) -> Hook:
    """Hold a group of units at ``values`` on the steps ``start <= t < stop``.

    Before each such step the group's units in the agent's state are set to ``values`` (and
    again after the step, so the recorded state shows them held): the rest of the network
    runs on as usual, reading the clamped units (the bottleneck clamp of Tani, Nishimoto &
    Paine 2008, Fig. 17; the slow-unit lesion of Tani 2014, §III-D).

    Parameters
    ----------
    group : str or indices
        A unit group of the agent (``model.unit_groups()``; for a controller also indices).
    values : array_like, broadcast to (B, n_group), optional
        Default: the values the group has when the clamp starts ("fix the group constant").
    start, stop : int
        The steps on which the clamp holds (``stop=None``: to the end).
    what : {"a", "u"}
        Clamp activations or potentials.
    agent : agent or str, optional
        Which agent of a blend/switch (default: the only one with units).

    Notes
    -----
    The output a model computes *within* a step comes from the state after its update, so for a
    model whose readout reads the clamped units directly (a CTRNN's dense readout) the clamp
    lags by that one update; the Jordan models and the MTRNN's slow units feed the output only
    through the next step and are held exactly.
    """
    return _Clamp(group, values, start=start, stop=stop, what=what, agent=agent)


class _Noise(Hook):
    name = "noise"

    def __init__(self, group, std, rng, *, start, stop, what, agent):
        self.group, self.what, self.who = group, what, agent
        self.rng = check_generator("rng", rng)
        self.std = check_finite_array("std", std)
        if np.any(self.std < 0):
            raise ValueError(f"std must be >= 0, got {std!r}")
        if what not in ("a", "u"):
            raise ValueError(f"what must be 'a' or 'u', got {what!r}")
        self.start_, self.stop = _window(start, stop)
        self.drawn = None

    def start(self, env, agent) -> None:
        self.agent = _target(agent, f"noise({self.group!r})", "set_units", self.who)
        n = len(self.agent.check_group(self.group))
        try:
            np.broadcast_to(self.std, (env.B, n))
        except ValueError:
            raise ValueError(
                f"noise({self.group!r}): std of shape {self.std.shape} does not broadcast to "
                f"(B={env.B}, {n} units)"
            ) from None
        self.shape = (env.B, n)
        self.drawn = None

    def before_step(self, t: int, env, agent) -> None:
        if not _in(t, self.start_, self.stop):
            self.drawn = np.zeros(self.shape)
            return
        self.drawn = self.std * self.rng.standard_normal(self.shape)
        v = self.agent.get_units(self.group, what=self.what)
        if self.what == "a":  # keep activations inside the sigmoid's range
            v = np.clip(v + self.drawn, 1e-6, 1 - 1e-6)
        else:
            v = v + self.drawn
        self.agent.set_units(self.group, v, what=self.what)

    def record(self) -> dict:
        return {} if self.drawn is None else {"noise": self.drawn}


def noise(
    group,
    std,
    rng: np.random.Generator,
    *,
    start: int = 0,
    stop: int | None = None,
    what: str = "u",
    agent=None,
) -> Hook:
    """Add ``std * N(0, 1)`` to a group of units before each step ``start <= t < stop``.

    Parameters
    ----------
    group : str or indices
    std : float or array_like, broadcast to (B, n_group)
    rng : numpy.random.Generator
        The source of the noise (the same seed gives the same run).
    what : {"u", "a"}
        Perturb potentials (default; Tani 2014, §III-C perturbs the slow context) or
        activations (clipped to (0, 1)).
    agent : agent or str, optional

    The noise drawn is recorded as ``Episode.hooks["noise.noise"]`` (B, T, n_group).
    """
    return _Noise(group, std, rng, start=start, stop=stop, what=what, agent=agent)


class _Lesion(Hook):
    name = "lesion"

    def __init__(self, cut, fix, at_step, agent):
        self.cut = [tuple(p) for p in cut]
        for p in self.cut:
            if len(p) != 2:
                raise ValueError(f"cut must be a list of (src_group, dst_group) pairs, got {p!r}")
        self.fix = fix
        self.at = check_integer("at_step", at_step, minimum=0)
        self.who = agent
        self.clamp = (
            None
            if fix is None
            else _Clamp(fix, None, start=self.at, stop=None, what="a", agent=agent)
        )

    def start(self, env, agent) -> None:
        self.agent = _target(agent, "lesion", "set_units", self.who)
        self.original = None
        is_model = callable(getattr(self.agent, "replace_model", None))
        for src, dst in self.cut:
            if is_model or src != "sensors":
                self.agent.check_group(src)
            if is_model or dst != "motors":
                self.agent.check_group(dst)
        if self.cut and not (is_model or callable(getattr(self.agent, "lesion", None))):
            raise ValueError(f"lesion: {self.agent!r} cannot have connections cut")
        if self.clamp is not None:
            self.clamp.start(env, agent)

    def before_step(self, t: int, env, agent) -> None:
        if t == self.at and self.cut:
            a = self.agent
            if hasattr(a, "replace_model"):
                self.original = a.model
                a.replace_model(a.model.lesioned(cut=self.cut))
            else:
                self.original = a.controller
                a.lesion(self.cut)
        if self.clamp is not None:
            self.clamp.before_step(t, env, agent)

    def after_act(self, t: int, env, agent) -> None:
        if self.clamp is not None:
            self.clamp.after_act(t, env, agent)

    def end(self, env, agent) -> None:
        if self.clamp is not None:
            self.clamp.end(env, agent)
        original, self.original = self.original, None
        if original is None:
            return
        a = self.agent  # the intact network again, in the state the lesioned one reached
        if hasattr(a, "replace_model"):
            a.replace_model(original)
        else:
            original.u = a.controller.u.copy()
            a.controller = original


def lesion(cut=(), *, fix=None, at_step: int = 0, agent=None) -> Hook:
    """Lesion the agent's network from ``at_step`` on: cut connections, fix a group.

    Parameters
    ----------
    cut : list of (src_group, dst_group)
        Every connection from a unit of ``src_group`` to one of ``dst_group`` is removed
        (``model.lesioned(cut=...)``; the run continues from the same state). E.g. the
        decoupling test of Paine & Tani (2005): ``cut=[("lower", "bottleneck")]``.
    fix : str or indices, optional
        A group held constant at the values it has at ``at_step`` (the slow-unit lesion of
        Tani 2014, §III-D) — a :func:`clamp` without values.
    at_step : int
    agent : agent or str, optional

    The lesion lasts for the run: at its end the agent gets its intact network back (in the
    state the lesioned one reached).
    """
    return _Lesion(cut, fix, at_step, agent)


class _CutSense(Hook):
    name = "cut_sense"

    def __init__(self, dims, start, stop, agent):
        self.dims, self.who = dims, agent
        self.start_, self.stop = _window(start, stop)

    def start(self, env, agent) -> None:
        self.agent = _target(agent, "cut_sense", "input_dims", self.who)
        self.idx = self.agent.input_dims(self.dims)

    def before_step(self, t: int, env, agent) -> None:
        m = self.agent.mix
        if _in(t, self.start_, self.stop):
            m[self.idx] = 1.0
        elif self.stop is not None and t == self.stop:
            m[self.idx] = self.agent.base_mix[self.idx]


def cut_sense(dims, *, start: int = 0, stop: int | None = None, agent=None) -> Hook:
    """Cut a sense: on steps ``start <= t < stop`` the model reads its own prediction on the
    input ``dims`` instead of the world (per-dim mix = 1).

    With vision cut the robot still moves and the world still turns the head, but the network
    no longer sees it: the pantomime of Tani, Nishimoto & Paine (2008, §5) when the object is
    taken away, and motor imagery when every dim is cut.

    Parameters
    ----------
    dims : str, indices or bool mask
        Input dims of the model; a name looks up the agent's ``input_groups`` (for the humanoid:
        ``"vision"`` = head pan and tilt, ``"arm"``).
    start, stop : int
    agent : agent or str, optional
    """
    return _CutSense(dims, start, stop, agent)


class _SensorNoise(Hook):
    name = "sensor_noise"

    def __init__(self, std, rng, *, dims, start, stop):
        self.rng = check_generator("rng", rng)
        self.std = check_finite_array("std", std)
        if np.any(self.std < 0):
            raise ValueError(f"std must be >= 0, got {std!r}")
        self.dims = None if dims is None else np.asarray(dims, dtype=int).reshape(-1)
        self.start_, self.stop = _window(start, stop)

    def start(self, env, agent) -> None:
        n = env.n_sense if self.dims is None else self.dims.size
        if self.dims is not None and (self.dims.min() < 0 or self.dims.max() >= env.n_sense):
            raise ValueError(f"sensor_noise: dims must lie in [0, {env.n_sense})")
        self.shape = (env.B, n)
        np.broadcast_to(self.std, self.shape)

    def sensation(self, t: int, s: np.ndarray) -> np.ndarray:
        if not _in(t, self.start_, self.stop):
            return s
        s = s.copy()
        e = self.std * self.rng.standard_normal(self.shape)
        if self.dims is None:
            s += e
        else:
            s[:, self.dims] += e
        return s


def sensor_noise(
    std, rng: np.random.Generator, *, dims=None, start: int = 0, stop: int | None = None
) -> Hook:
    """Add ``std * N(0, 1)`` to the sensation (all dims or ``dims``) on steps in [start, stop).

    The world is not changed; the agent senses the noisy values (and the episode records them).
    """
    return _SensorNoise(std, rng, dims=dims, start=start, stop=stop)


class _ReplaceSense(Hook):
    name = "replace_sense"

    def __init__(self, values, *, dims, start, stop):
        self.values = check_finite_array("values", values)
        self.dims = np.asarray(dims, dtype=int).reshape(-1)
        if self.values.ndim > 3 or self.values.shape[-1:] != (self.dims.size,):
            raise ValueError(
                f"values must have shape ({self.dims.size},), (B, {self.dims.size}) or a record "
                f"(B, T, {self.dims.size}), got {self.values.shape}"
            )
        self.start_, self.stop = _window(start, stop)

    def start(self, env, agent) -> None:
        if self.dims.min() < 0 or self.dims.max() >= env.n_sense:
            raise ValueError(f"replace_sense: dims must lie in [0, {env.n_sense})")
        if self.values.ndim >= 2 and self.values.shape[0] != env.B:
            raise ValueError(f"{self.values.shape[0]} rows of values for B={env.B} robots")

    def sensation(self, t: int, s: np.ndarray) -> np.ndarray:
        if not _in(t, self.start_, self.stop):
            return s
        v = self.values
        if v.ndim == 3:  # a record: step t's row (its last one after it ends)
            v = v[:, min(t, v.shape[1] - 1)]
        s = s.copy()
        s[:, self.dims] = v
        return s


def replace_sense(values, *, dims, start: int = 0, stop: int | None = None) -> Hook:
    """The agent senses ``values`` on the sensation ``dims`` on steps in [start, stop), while the
    world runs on unchanged (only what the agent reads is replaced; the episode records it).

    ``values`` of shape (n,) or (B, n) hold the dims fixed (e.g. vision "as if the object were
    constantly in the centre", Tani, Nishimoto & Paine 2008, §5); a record (B, T, n) is replayed
    step by step, its row ``t`` at step ``t`` and its last row after it ends (e.g. what a teaching
    run saw, to open a loop through the senses).
    """
    return _ReplaceSense(values, dims=dims, start=start, stop=stop)
