"""What a run of the loop records: :class:`Episode`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Episode"]


@dataclass
class Episode:
    """One run of an agent in a world, batch-major (``[B, T, ...]`` like the tutor's ``Demos``).

    Attributes
    ----------
    sensation : ndarray, shape (B, T + 1, n_sense)
        What the agent sensed before each step ``t`` (after the sensation hooks), and the
        sensation after the last step at index ``T``.
    commands : ndarray, shape (B, T, n_command)
        The command sent to the world at each step (after the command hooks).
    events : dict of ndarray, shape (B, T, ...)
        The world's events of the step taken at ``t`` (e.g. ``grasp``, ``held``, ``collision``).
    world : dict of ndarray, shape (B, T + 1, ...)
        The world's physical state before each step and after the last (``obj_pos``, ``hands``,
        ``pose``, ...): the ground truth for judging a behaviour, never a sensation.
    agent : dict of ndarray, shape (B, T, ...)
        What the agent recorded at each step: for a model agent its input ``x`` and
        prediction ``y``, and (``record_states``) the activations of its units after the step
        as ``"units"`` (indexed by ``model.unit_groups()``) and its state's arrays as
        ``"state.<name>"``; blended and switched agents prefix their parts with ``a.`` / ``b.``.
        Steps on which a part did not act hold NaN.
    hooks : dict of ndarray, shape (B, T, ...)
        What the hooks recorded (e.g. the noise drawn), keyed ``"<hook>.<name>"`` (with the
        hook's position, ``"noise[2].noise"``, when two hooks share a name).
    final : dict
        The world's summary at the end (``HumanoidWorld.state()``, ``ObjectsWorld.events()``,
        the maze's collisions and goals).
    sense_names : tuple of str or None
        Names of the sensation dims, when the world has them.
    """

    sensation: np.ndarray
    commands: np.ndarray
    events: dict = field(default_factory=dict)
    world: dict = field(default_factory=dict)
    agent: dict = field(default_factory=dict)
    hooks: dict = field(default_factory=dict)
    final: dict = field(default_factory=dict)
    sense_names: tuple | None = None

    @property
    def B(self) -> int:
        """Number of robots (rows)."""
        return int(self.sensation.shape[0])

    @property
    def n_steps(self) -> int:
        """Number of steps ``T``."""
        return int(self.commands.shape[1])

    def count(self, event: str) -> np.ndarray:
        """Steps on which ``event`` was true, per row, shape (B,) (an onset event such as
        ``grasp`` or ``collision`` gives the number of onsets)."""
        if event not in self.events:
            raise KeyError(f"no event {event!r}; this episode has {sorted(self.events)}")
        return (
            np.asarray(self.events[event], dtype=bool)
            .reshape(self.B, self.n_steps, -1)
            .any(axis=-1)
            .sum(axis=1)
        )

    def batch(self, lengths=None, index=None):
        """The episode as next-step training data: ``inputs = sensation[:, :-1]``, ``targets =
        sensation[:, 1:]`` (what the robot sensed, e.g. the blended trajectories that the
        developmental tutoring of chapter 06 re-learns).

        Parameters
        ----------
        lengths : array_like of int, shape (B,), optional
            Samples that count per row (e.g. a demonstration plan's ``lengths``); later steps
            are masked out. Default: all ``T + 1`` samples.
        index : array_like of int, shape (B,), optional
            Training-sequence index of each row (default ``0..B-1``).

        Returns
        -------
        seqbook.nn.Batch
        """
        from seqbook.nn import Batch

        T = self.n_steps
        if T < 1:
            raise ValueError("an episode of 0 steps has no next-step pairs")
        mask = None
        if lengths is not None:
            n = np.asarray(lengths)
            if n.shape != (self.B,) or n.dtype.kind not in "iu" or n.min() < 2 or n.max() > T + 1:
                raise ValueError(
                    f"lengths must be {self.B} integers in [2, {T + 1}] (samples per row), got "
                    f"{np.asarray(lengths).tolist()}"
                )
            mask = (np.arange(T)[None, :] < (n[:, None] - 1)).astype(float)
        idx = None if index is None else np.asarray(index)
        return Batch(self.sensation[:, :-1], self.sensation[:, 1:], mask, idx)

    def __repr__(self) -> str:
        def shapes(d):
            return ", ".join(f"{k} {tuple(np.shape(v))}" for k, v in d.items()) or "-"

        ev = ", ".join(f"{k} {int(self.count(k).sum())}" for k in self.events) or "-"
        return (
            f"Episode(B={self.B}, steps={self.n_steps},\n"
            f"  sensation {self.sensation.shape}, commands {self.commands.shape},\n"
            f"  events (steps true, all rows): {ev},\n"
            f"  world: {shapes(self.world)},\n"
            f"  agent: {shapes(self.agent)},\n"
            f"  hooks: {shapes(self.hooks)},\n"
            f"  final: {', '.join(self.final) or '-'})"
        )


class Recorder:
    """Collects per-step dicts of (B, ...) arrays into (B, T(+1), ...) arrays.

    Keys may appear late or skip steps; the missing entries of a float array are NaN, of a
    bool array False, of an integer array -1.
    """

    def __init__(self, B: int, n: int):
        self.B, self.n = B, n
        self.data: dict[str, np.ndarray] = {}

    def put(self, t: int, values: dict, prefix: str = "") -> None:
        for k, v in values.items():
            key = prefix + k
            v = np.asarray(v)
            if v.ndim == 0 or v.shape[0] != self.B:
                v = np.broadcast_to(v, (self.B,) + v.shape)
            arr = self.data.get(key)
            if arr is None:
                if v.dtype.kind == "b":
                    fill, dt = False, bool
                elif v.dtype.kind in "iu":
                    fill, dt = -1, np.int64
                else:
                    fill, dt = np.nan, np.result_type(v.dtype, np.float32)
                arr = np.full((self.B, self.n) + v.shape[1:], fill, dtype=dt)
                self.data[key] = arr
            if arr.shape[2:] != v.shape[1:]:
                raise ValueError(
                    f"record {key!r} changed shape from {arr.shape[2:]} to {v.shape[1:]} at step {t}"
                )
            arr[:, t] = v
