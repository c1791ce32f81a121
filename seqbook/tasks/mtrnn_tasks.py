"""The tasks of Tani (2014, §III-C; Yamashita & Tani 2008): primitive chains and how to read them.

Five *basic* tasks, each from the home posture and back to it, chain the humanoid's landed
primitives (:mod:`seqbook.tasks.primitives`) into the paper's behaviour primitives:

========  =================================================================================
symbol    what the world shows (judged from the object and the world's events)
========  =================================================================================
``G``     a grasp (the world's ``grasp`` event): the reach (``approach``) and ``grasp``
``UD``    one up–down cycle of the held object: ``lift`` 5 cm, ``put_down``
``LR``    one left–right cycle: ``move_left`` 5 cm, ``move_right`` 5 cm (dragged on the table)
``FB``    one forward–backward cycle: ``move_forward`` 4 cm, ``move_backward`` 4 cm
``R``     the release (the world's ``release`` event)
``CL``    a clap (``clap_ready``, then ``clap``; no object)
``TL``    a touch of the object's top with the left hand (``hover``, ``touch_left``)
========  =================================================================================

The tasks (our choice of chains and counts; the paper states the primitives, not the chains).
Each cyclic primitive repeats three times in its basic task (an earlier version taught task 2
as LR × 2; three, as in tasks 1 and 3, makes the counts uniform). No basic task contains a
novel task's transitions (UD → LR; a touch after a release):

======  ==========================================  =========================================
task    primitives                                  symbols read from the world
======  ==========================================  =========================================
1       reach, grasp, UD × 3, release, home         ``G UD UD UD R``
2       reach, grasp, LR × 3, release, home         ``G LR LR LR R``
3       reach, grasp, FB × 3, release, home         ``G FB FB FB R``
4       clap × 3, home                              ``CL CL CL``
5       hover, touch (left) × 2, home               ``TL TL``
6       reach, grasp, UD × 3, LR × 3, release, home ``G UD UD UD LR LR LR R``  (novel)
7       reach, grasp, FB × 3, release, touch, home  ``G FB FB FB R TL``        (novel)
======  ==========================================  =========================================

What the paper fixes about the basic chains, and what it leaves to us (Tani 2014, §III-C, in
our words): each of its five basic tasks makes a different sequence of behaviour primitives
— reaching, up–down, left–right, forward–backward, each a stated number of times — from home
and back to home; one primitive, the clap, does not involve the object, and the task made of
it (its task 5, our 4) is the one taught without moving the object; the novel tasks are new
combinations of primitives learned before. Which primitives each basic task chains, in which
order and how many times, is drawn in its Fig. 9, which we do not have. An alternative set,
``CHAINED_SET`` (session 14; measured, not adopted, see
:mod:`seqbook.experiments.tani2014_mtrnn`), chains two *different* primitives, two cycles
each, in four of the five tasks — ``G UD UD FB FB R``, ``G LR LR UD UD R``, ``G FB FB LR LR R``,
``CL CL CL`` and ``TL TL CL CL`` — with neither novel transition; :func:`use_basic_set` switches
``TASKS`` and ``EXPECTED`` between it and the default (``SINGLE_PRIMITIVE_SET``), and
:func:`transitions` lists a task's junctions.

Every task also ends at home (all arm joints within ``HOME_TOL`` rad of ``HOME``). The object
stands at the 5 positions of layout ``tani2014_mtrnn`` (2 cm apart). Primitive labels of the
tutor are kept for analysis only (:func:`primitive_symbols` maps them to the symbols).

:func:`read_symbols` turns an episode's world record (object positions, events, held) into the
symbol sequence; :func:`judge` compares it with a task's expected sequence. Neither looks at
a network.

Examples
--------
>>> import numpy as np
>>> from seqbook.tasks.mtrnn_tasks import EXPECTED, demonstrations, judge
>>> d = demonstrations(4, np.random.default_rng(0), positions=["2"])
>>> EXPECTED[4], judge(4, obj_pos=d.obj_pos, events=d.events, held=d.held, sense=d.sense,
...                    lengths=d.lengths)["success"].tolist()
(('CL', 'CL', 'CL'), [True])
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_finite_array, check_generator
from seqbook.robots import humanoid as hum
from seqbook.tasks.positions import object_positions

__all__ = [
    "AMPLITUDES",
    "BASIC_TASKS",
    "EXPECTED",
    "HOME_TOL",
    "LAYOUT",
    "TOP",
    "NOVEL_TASKS",
    "SYMBOLS",
    "TASKS",
    "CHAINED_SET",
    "SINGLE_PRIMITIVE_SET",
    "demonstrations",
    "judge",
    "primitive_symbols",
    "read_symbols",
    "transitions",
    "use_basic_set",
]

LAYOUT = "tani2014_mtrnn"
#: Taught amplitudes of the cyclic primitives [m] (object displacement along z, y, x).
AMPLITUDES = {"UD": 0.05, "LR": 0.05, "FB": 0.04}
#: a hand more than this above the object's centre touches it from above [m] (box half height 3 cm)
TOP = 0.02
#: Arm joints within this many rad of HOME count as "back home".
HOME_TOL = 0.2

_UD = [("lift", {"height": AMPLITUDES["UD"]}), "put_down"]
_LR = [
    ("move_left", {"distance": AMPLITUDES["LR"]}),
    ("move_right", {"distance": AMPLITUDES["LR"]}),
]
_FB = [
    ("move_forward", {"distance": AMPLITUDES["FB"]}),
    ("move_backward", {"distance": AMPLITUDES["FB"]}),
]
_REACH = ["approach", "grasp"]
_END = ["release", "home"]

#: Task number -> primitive chain (for ``seqbook.tasks.tutor.demonstrations``).
TASKS: dict[int, list] = {
    1: _REACH + _UD * 3 + _END,
    2: _REACH + _LR * 3 + _END,
    3: _REACH + _FB * 3 + _END,
    4: ["clap_ready", "clap", "clap", "clap", "home"],
    5: ["hover", "touch_left", "touch_left", "home"],
    6: _REACH + _UD * 3 + _LR * 3 + _END,
    7: _REACH + _FB * 3 + ["release", "hover", "touch_left", "home"],
}
BASIC_TASKS = (1, 2, 3, 4, 5)
NOVEL_TASKS = (6, 7)

#: Task number -> the symbol sequence the world must show.
EXPECTED: dict[int, tuple] = {
    1: ("G", "UD", "UD", "UD", "R"),
    2: ("G", "LR", "LR", "LR", "R"),
    3: ("G", "FB", "FB", "FB", "R"),
    4: ("CL", "CL", "CL"),
    5: ("TL", "TL"),
    6: ("G", "UD", "UD", "UD", "LR", "LR", "LR", "R"),
    7: ("G", "FB", "FB", "FB", "R", "TL"),
}
#: The default basic set (tasks 1-5 above): task -> (chain, expected symbols).
SINGLE_PRIMITIVE_SET: dict[int, tuple] = {k: (list(TASKS[k]), EXPECTED[k]) for k in BASIC_TASKS}
#: An alternative basic set (our choice, session 14; measured, not adopted): four tasks each
#: change between two different primitives (UD → FB, LR → UD, FB → LR, TL → CL), two cycles
#: each; the clap task stays the paper's one without the object. No UD → LR, no touch after a
#: release, no count of three (both novel tasks count three).
CHAINED_SET: dict[int, tuple] = {
    1: (_REACH + _UD * 2 + _FB * 2 + _END, ("G", "UD", "UD", "FB", "FB", "R")),
    2: (_REACH + _LR * 2 + _UD * 2 + _END, ("G", "LR", "LR", "UD", "UD", "R")),
    3: (_REACH + _FB * 2 + _LR * 2 + _END, ("G", "FB", "FB", "LR", "LR", "R")),
    4: (["clap_ready", "clap", "clap", "clap", "home"], ("CL", "CL", "CL")),
    5: (
        ["hover", "touch_left", "touch_left", "clap_ready", "clap", "clap", "home"],
        ("TL", "TL", "CL", "CL"),
    ),
}
SYMBOLS = ("G", "UD", "LR", "FB", "R", "CL", "TL", "TR")

_PRIMITIVE_SYMBOL = {
    "approach": "reach",
    "grasp": "reach",
    "lift": "UD",
    "put_down": "UD",
    "move_left": "LR",
    "move_right": "LR",
    "move_forward": "FB",
    "move_backward": "FB",
    "release": "release",
    "home": "home",
    "clap_ready": "CL",
    "clap": "CL",
    "hover": "TL",
    "touch_left": "TL",
}


def _check_task(task) -> int:
    if isinstance(task, bool) or not isinstance(task, (int, np.integer)) or int(task) not in TASKS:
        raise ValueError(f"task must be one of {sorted(TASKS)}, got {task!r}")
    return int(task)


def demonstrations(task, rng: np.random.Generator, *, positions=None, repeats: int = 1, **kw):
    """The tutor's demonstrations of ``task`` at the layout's positions.

    Parameters
    ----------
    task : int
        1-7 (see the module's table).
    rng : numpy.random.Generator
    positions : sequence of str, optional
        Positions of layout ``tani2014_mtrnn`` (default all 5, ``"0"`` … ``"4"``).
    repeats : int
        Demonstrations per position.
    **kw
        For :func:`seqbook.tasks.tutor.demonstrations` (``object_sigma``, ``timing``, ``noise``).

    Returns
    -------
    Demos
        ``B = len(positions) * repeats`` demonstrations (position-major).
    """
    from seqbook.tasks.tutor import demonstrations as demos

    task = _check_task(task)
    check_generator("rng", rng)
    _, xy = object_positions(LAYOUT, positions)
    xy = np.repeat(xy, int(repeats), axis=0)
    return demos(TASKS[task], len(xy), rng, object_xy=xy, **kw)


def use_basic_set(name: str) -> None:
    """Set the basic tasks 1-5 of ``TASKS`` and ``EXPECTED`` in place to ``"single"`` (the
    default, ``SINGLE_PRIMITIVE_SET``) or ``"chained"`` (``CHAINED_SET``), for diagnostics that
    compare the two; the novel tasks stay. Modules that read ``TASKS`` at call time (the tutor's
    :func:`demonstrations`, :func:`judge`) follow it."""
    sets = {"single": SINGLE_PRIMITIVE_SET, "chained": CHAINED_SET}
    if name not in sets:
        raise ValueError(f"name must be one of {sorted(sets)}, got {name!r}")
    for k, (chain, want) in sets[name].items():
        TASKS[k], EXPECTED[k] = list(chain), tuple(want)


def transitions(task) -> set:
    """The changes from one symbol to a different one in ``EXPECTED[task]``, with ``"home"`` at
    both ends: ``transitions(4) == {("home", "CL"), ("CL", "home")}``."""
    s = ("home", *EXPECTED[_check_task(task)], "home")
    return {(a, b) for a, b in zip(s[:-1], s[1:]) if a != b}


def primitive_symbols(label_names) -> tuple:
    """The symbol (``reach``, ``UD``, ``LR``, ``FB``, ``release``, ``home``, ``CL``, ``TL``) of each
    tutor label name (for shading figures; analysis only)."""
    return tuple(_PRIMITIVE_SYMBOL.get(n, n) for n in label_names)


def _cycles(x: np.ndarray, rise: float, abort: float):
    """Per-step completion flags of rise-and-fall cycles, and of aborted rises.

    ``x`` (B, T). A cycle is a rise of more than ``rise`` above the lowest value since the last
    cycle, then a fall of more than ``rise`` below the highest value since (so a signal that
    creeps between cycles is still read right). Returns ``done`` (B, T), True at the step a
    cycle completes, and ``aborted`` (B, T), True where a rise of more than ``abort`` (but not
    ``rise``) falls back by more than ``abort``.
    """
    B, T = x.shape
    up = np.zeros(B, bool)
    lo = x[:, 0].copy()  # while down: the base of the coming rise
    hi = x[:, 0].copy()  # the highest point since the base (down) or since the rise (up)
    done = np.zeros((B, T), bool)
    aborted = np.zeros((B, T), bool)
    for t in range(T):
        xt = x[:, t]
        new_base = ~up & (xt < lo)
        lo = np.where(new_base, xt, lo)
        hi = np.where(new_base, xt, np.maximum(hi, xt))
        rose = ~up & (xt - lo > rise)
        fell = up & (hi - xt > rise)
        gave_up = ~up & ~rose & (hi - lo > abort) & (hi - xt > abort)
        done[:, t] = fell
        aborted[:, t] = gave_up
        up = (up | rose) & ~fell
        restart = fell | gave_up
        lo = np.where(restart, xt, lo)
        hi = np.where(restart, xt, hi)
    return done, aborted


def read_symbols(
    obj_pos, events, held, *, hands=None, lengths=None, rise: float = 0.6, abort: float = 0.45
):
    """The primitive symbols an episode shows, in order, read from the world's record.

    A cyclic primitive (``UD``, ``LR``, ``FB``) counts when the object, along z, y or x, rises
    by more than ``rise`` × its taught amplitude (``AMPLITUDES``) and falls back by as much; it
    is placed at the step it falls back. Rises and falls are measured from the lowest and
    highest points since the last cycle, not from the start: a dragged or set-down box creeps
    by a few millimetres per cycle. ``G`` and ``R`` are
    the world's grasp and release onsets, ``CL`` its clap onsets, ``TL`` / ``TR`` a touch onset of
    one hand alone while nothing is held and no grasp follows within 5 steps (with ``hands``:
    and that hand is above the object's top half, a touch from above, not a side contact).

    Parameters
    ----------
    obj_pos : array_like, shape (B, T, 3)
        Object centre [m] per step (``episode.world["obj_pos"]`` or ``demos.obj_pos``).
    events : dict of (B, T) bool
        The world's events (``episode.events``).
    held : array_like of bool, shape (B, T)
    hands : array_like, shape (B, T, 2, 3), optional
        Hand centres [m] (``episode.world["hands"]``).
    lengths : array_like of int, shape (B,), optional
        Steps that count per episode (default all).
    rise, abort : float
        Shares of the amplitude: a full cycle rises and falls by ``rise``; a rise by more than
        ``abort`` that falls back without reaching ``rise`` is an unfinished primitive.

    Returns
    -------
    symbols : list of tuple of str
        One sequence per episode.
    aborted : ndarray of int, shape (B,)
        Unfinished primitives (see ``abort``).
    """
    P = check_finite_array("obj_pos", obj_pos, ndim=3, shape=(None, None, 3))
    H = np.asarray(held, dtype=bool)
    if H.ndim != 2 or H.shape[0] != P.shape[0]:
        raise ValueError(f"held must have shape (B={P.shape[0]}, T), got {H.shape}")
    # an episode's snapshots have one step more than its events: read the common steps
    T = min(P.shape[1], H.shape[1])
    P, H = P[:, :T], H[:, :T]
    B = P.shape[0]
    ev = {}
    for k in ("grasp", "release", "clap", "touch_left", "touch_right"):
        if k not in events:
            raise ValueError(f"events must hold the world's {k!r} flags, got {sorted(events)}")
        e = np.asarray(events[k], dtype=bool)[:, :T]
        if e.shape[0] != B:
            raise ValueError(f"events[{k!r}] must have shape (B={B}, T), got {e.shape}")
        if e.shape[1] < T:
            e = np.concatenate([e, np.zeros((B, T - e.shape[1]), bool)], axis=1)
        ev[k] = e
    L = np.full(B, T) if lengths is None else np.minimum(np.asarray(lengths, dtype=int), T)
    valid = np.arange(T)[None] < L[:, None]
    d = P - P[:, :1]
    marks: dict[str, np.ndarray] = {}
    aborted = np.zeros(B, int)
    for sym, axis in (("UD", 2), ("LR", 1), ("FB", 0)):
        a = AMPLITUDES[sym]
        done, ab = _cycles(d[..., axis], rise * a, abort * a)
        marks[sym] = done & valid
        aborted += (ab & valid).sum(1)

    def onsets(flags):
        prev = np.concatenate([np.zeros((B, 1), bool), flags[:, :-1]], axis=1)
        return flags & ~prev & valid

    marks["G"] = onsets(ev["grasp"])
    marks["R"] = onsets(ev["release"])
    marks["CL"] = onsets(ev["clap"])
    g_soon = np.zeros((B, T), bool)
    for k in range(6):
        g_soon[:, : T - k] |= ev["grasp"][:, k:]
    free = ~H & ~g_soon
    above = np.ones((B, T, 2), bool)
    if hands is not None:
        Hd = check_finite_array("hands", hands, ndim=4, shape=(B, None, 2, 3))[:, :T]
        above = Hd[..., 2] - P[:, :, None, 2] > TOP
    marks["TL"] = onsets(ev["touch_left"]) & ~ev["touch_right"] & free & above[..., 0]
    marks["TR"] = onsets(ev["touch_right"]) & ~ev["touch_left"] & free & above[..., 1]
    order = {s: i for i, s in enumerate(SYMBOLS)}
    out = []
    for b in range(B):
        items = [(int(t), order[s], s) for s, m in marks.items() for t in np.flatnonzero(m[b])]
        out.append(tuple(s for _, _, s in sorted(items)))
    return out, aborted


def _counts(symbols) -> dict:
    """Run-length counts: ``("G", "UD", "UD")`` -> ``[("G", 1), ("UD", 2)]``."""
    runs = []
    for s in symbols:
        if runs and runs[-1][0] == s:
            runs[-1][1] += 1
        else:
            runs.append([s, 1])
    return [tuple(r) for r in runs]


def judge(
    task, *, obj_pos, events, held, sense, hands=None, lengths=None, rise=0.6, abort=0.45
) -> dict:
    """Did each episode perform ``task``? Judged from the world's record only.

    Success: the symbols read by :func:`read_symbols` are exactly ``EXPECTED[task]`` (the
    primitives in order, each the stated number of times, nothing dropped or added) and the
    arm ends at home (every arm joint within ``HOME_TOL`` of ``HOME`` at the last counted step).

    Parameters
    ----------
    task : int
    obj_pos, events, held, hands, lengths, rise, abort
        As for :func:`read_symbols`.
    sense : array_like, shape (B, T, 10)
        The scaled sensations (the arm joints are its last 8 dims).

    Returns
    -------
    dict
        ``success`` (B,) bool, ``symbols`` (list of tuples), ``runs`` (list of (symbol, count)
        lists), ``count_error`` (B,) int (sum over the expected runs of |count - expected|, for
        the runs that line up), ``sequence_ok`` (B,), ``home`` (B,), ``aborted`` (B,).
    """
    task = _check_task(task)
    S = check_finite_array("sense", sense, ndim=3, shape=(None, None, 10))
    B = S.shape[0]
    T = min(S.shape[1], np.shape(held)[1])
    symbols, aborted = read_symbols(
        obj_pos, events, held, hands=hands, lengths=lengths, rise=rise, abort=abort
    )
    L = np.full(B, T) if lengths is None else np.minimum(np.asarray(lengths, dtype=int), T)
    last = S[np.arange(B), L - 1]
    q = hum.unscale_joints(last)[:, 2:]
    home = np.abs(q - hum.HOME).max(-1) < HOME_TOL
    want = EXPECTED[task]
    seq_ok = np.array([s == want for s in symbols])
    runs = [_counts(s) for s in symbols]
    want_runs = _counts(want)
    count_err = np.zeros(B, int)
    for b, r in enumerate(runs):
        got = {}
        for sym, n in r:
            got.setdefault(sym, []).append(n)
        for sym, n in want_runs:
            have = got.get(sym, [])
            count_err[b] += abs((have.pop(0) if have else 0) - n)
    return {
        "success": seq_ok & home,
        "symbols": symbols,
        "runs": runs,
        "count_error": count_err,
        "sequence_ok": seq_ok,
        "home": home,
        "aborted": aborted,
    }
