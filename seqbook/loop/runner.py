"""The closed loop: an agent acting in a world, step by step, with hooks."""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_integer
from seqbook.loop.agents import leaves
from seqbook.loop.episode import Episode, Recorder
from seqbook.loop.hooks import Hook
from seqbook.loop.worlds import MazeEnv, as_env

__all__ = ["run"]

_PARTS = ("world", "agent", "hooks")


def _check_agent(agent) -> None:
    for m in ("reset", "act"):
        if not callable(getattr(agent, m, None)):
            raise TypeError(
                f"agent must have reset(world) and act(t, sensation) (a tutor, ModelAgent, "
                f"ControllerAgent, FunctionAgent, blend or switch); a {type(agent).__name__} has "
                f"no {m}()"
            )


def _check_hooks(hooks) -> list:
    if isinstance(hooks, Hook):
        hooks = [hooks]
    out = list(hooks)
    for h in out:
        if not any(
            callable(getattr(h, m, None))
            for m in ("before_step", "sensation", "after_act", "command")
        ):
            raise TypeError(f"hooks must be seqbook.loop hooks, got {type(h).__name__}")
    return out


def _name(agent) -> str:
    return getattr(agent, "name", type(agent).__name__)


def run(
    agent,
    world,
    n_steps: int,
    *,
    hooks=(),
    record=("world", "agent", "hooks"),
    progress: bool = False,
    **env_options,
) -> Episode:
    """Run ``agent`` in ``world`` for ``n_steps`` control steps.

    Each step ``t``: the hooks' ``before_step``; the sensation ``s_t = world.sense()`` (through
    the hooks' ``sensation``); ``command = agent.act(t, s_t)``; the hooks' ``after_act`` and
    ``command``; ``events = world.step(command)``. One Python loop over time; everything inside
    is batched over the world's ``B`` robots.

    Parameters
    ----------
    agent
        A tutor of :mod:`seqbook.tasks`, a :class:`~seqbook.loop.ModelAgent`,
        :class:`~seqbook.loop.ControllerAgent`, :class:`~seqbook.loop.FunctionAgent`, or a
        :func:`~seqbook.loop.blend` / :func:`~seqbook.loop.switch` of them: anything with
        ``reset(world)`` and ``act(t, sensation) -> command``.
    world : HumanoidWorld, ObjectsWorld, MazeWorld, MazeRobots, BatchMaze or an Env
        Stepped from its current state (build a fresh world per episode). A bare world is
        wrapped by :func:`~seqbook.loop.as_env` with ``env_options``.
    n_steps : int
    hooks : Hook or sequence of Hook
        Interventions (:mod:`seqbook.loop.hooks`), applied in the order given.
    record : iterable of {"world", "agent", "hooks"}
        What to keep besides sensations, commands and events: the world's snapshots, the
        agent's records (model input, prediction, units), the hooks' records.
    progress : bool
        A tqdm progress bar over the steps.
    **env_options
        For the env of a bare world (``sense="ball"`` for the humanoid, ``poses`` for a
        ``BatchMaze``).

    Returns
    -------
    Episode

    Raises
    ------
    ValueError
        A command of the wrong shape or non-finite (the message names the agent and the shape
        the world expects), a hook naming an unknown unit group or input dim, a perturbation the
        world does not have.

    Examples
    --------
    >>> import numpy as np
    >>> from seqbook.robots.humanoid import HOME, HumanoidWorld
    >>> from seqbook.loop import FunctionAgent, run
    >>> still = FunctionAgent(lambda s: np.tile(HOME, (len(s), 1)), name="still")
    >>> ep = run(still, HumanoidWorld(2), 5)
    >>> ep.sensation.shape, ep.commands.shape, ep.events["grasp"].shape
    ((2, 6, 10), (2, 5, 8), (2, 5))
    >>> run(FunctionAgent(lambda s: np.zeros((2, 7))), HumanoidWorld(2), 1)
    Traceback (most recent call last):
        ...
    ValueError: function returned a command of shape (2, 7); HumanoidEnv expects arm joint targets of shape (B=2, 8)
    """
    n_steps = check_integer("n_steps", n_steps, minimum=0)
    _check_agent(agent)
    hooks = _check_hooks(hooks)
    record = {record} if isinstance(record, str) else set(record)
    if not record <= set(_PARTS):
        raise ValueError(f"record must name parts of {_PARTS}, got {sorted(record)}")
    env = as_env(world, **env_options)
    B = env.B
    agent.reset(env.world)
    for leaf in leaves(agent):
        attach = getattr(leaf, "attach_env", None)
        if callable(attach):
            attach(env)
    for h in hooks:
        if callable(getattr(h, "start", None)):
            h.start(env, agent)
    before = [h for h in hooks if callable(getattr(h, "before_step", None))]
    on_sense = [h for h in hooks if callable(getattr(h, "sensation", None))]
    after = [h for h in hooks if callable(getattr(h, "after_act", None))]
    on_cmd = [h for h in hooks if callable(getattr(h, "command", None))]

    sensation = np.empty((B, n_steps + 1, env.n_sense))
    commands = np.empty((B, n_steps, env.n_command))
    events = Recorder(B, n_steps)
    snaps = Recorder(B, n_steps + 1) if "world" in record else None
    agent_rec = Recorder(B, n_steps) if "agent" in record else None
    hook_rec = Recorder(B, n_steps) if "hooks" in record else None
    has_record = callable(getattr(agent, "record", None))
    who = _name(agent)
    names = [getattr(h, "name", type(h).__name__) for h in hooks]
    prefixes = [f"{n}." if names.count(n) == 1 else f"{n}[{i}]." for i, n in enumerate(names)]

    steps = range(n_steps)
    if progress:
        from tqdm.auto import tqdm

        steps = tqdm(steps, desc="loop", leave=False)
    try:
        for t in steps:
            for h in before:
                h.before_step(t, env, agent)
            s = env.sense()
            for h in on_sense:
                s = h.sensation(t, s)
            if snaps is not None:
                snaps.put(t, env.snapshot())
            sensation[:, t] = s
            c = env.check_command(agent.act(t, s), who)
            for h in after:
                h.after_act(t, env, agent)
            for h in on_cmd:
                c = env.check_command(h.command(t, c), f"hook {h!r}")
            commands[:, t] = c
            if agent_rec is not None and has_record:
                agent_rec.put(t, agent.record())
            if hook_rec is not None:
                for h, prefix in zip(hooks, prefixes):
                    r = h.record() if callable(getattr(h, "record", None)) else {}
                    if r:
                        hook_rec.put(t, r, prefix=prefix)
            events.put(t, env.step(c))
    finally:  # a lesion or a controller clamp is undone even when a step fails
        for h in hooks:
            if callable(getattr(h, "end", None)):
                h.end(env, agent)
    s = env.sense()
    if snaps is not None:
        snaps.put(n_steps, env.snapshot())
    sensation[:, n_steps] = s
    final = env.summary()
    if isinstance(env, MazeEnv) and env.maze is not None and snaps is not None and n_steps:
        final["goal"] = env.maze.goals_reached(np.swapaxes(snaps.data["pose"], 0, 1))
    return Episode(
        sensation=sensation,
        commands=commands,
        events=events.data,
        world={} if snaps is None else snaps.data,
        agent={} if agent_rec is None else agent_rec.data,
        hooks={} if hook_rec is None else hook_rec.data,
        final=final,
        sense_names=env.sense_names,
    )
