"""Named object positions on the humanoid's table, as the papers' experiments use them.

Coordinates are the object centre ``(x, y)`` in metres in the world frame of
:mod:`seqbook.robots.humanoid` (``x`` forward from the torso, ``y`` to the robot's left; the
table spans x in [0.08, 0.40], y in [-0.25, 0.25]); "left" is the robot's left (+y). The
papers name the positions but give no coordinates, so every number below is a textbook
choice inside the reach of the tutor of :mod:`seqbook.tasks.tutor` (every task of a layout
succeeds at every position of it, judged in the world; ``tests/test_positions.py``).

==================  ==========================================================================
layout              positions (x, y) [m]
==================  ==========================================================================
``tani2008_exp1``   Tani, Nishimoto & Paine 2008, §3 (experiment 1): ``left`` (0.16, 0.04),
                    ``centre`` (0.16, 0.00), ``right`` (0.16, −0.04); the generalisation test
                    of Fig. 5 puts the object 1-5 cm further left than ``left``:
                    ``left+1`` … ``left+5`` = (0.16, 0.05) … (0.16, 0.09)
``tani2008_exp2``   experiment 2 (§4, Fig. 9): training positions ``0`` … ``5`` on a 2 × 3
                    grid, x in {0.15, 0.19} × y in {0.03, 0.00, −0.03} (0-2 near, 3-5 far,
                    each left to right); test positions ``6`` (0.17, 0.015) and ``7``
                    (0.17, −0.015) between them, ``8`` (0.21, 0.00) beyond the grid
``tani2014_mtrnn``  Tani 2014, §III-C (Yamashita & Tani 2008): five positions 2 cm apart,
                    ``0`` … ``4`` = (0.16, 0.04), (0.16, 0.02), (0.16, 0.00), (0.16, −0.02),
                    (0.16, −0.04), left to right
``tani2014_chaos``  Tani 2014, §III-D (Namikawa et al. 2011): the places the object is carried
                    between, ``left`` (0.16, 0.10), ``centre`` (0.16, 0.00), ``right``
                    (0.16, −0.10) — 10 cm apart, the tutor's default ``move_left`` distance
==================  ==========================================================================

Examples
--------
>>> from seqbook.tasks.positions import object_position, object_positions
>>> object_position("left", layout="tani2008_exp1").tolist()
[0.16, 0.04]
>>> object_position("left+2").tolist()
[0.16, 0.06]
>>> names, xy = object_positions("tani2014_mtrnn")
>>> names, xy.shape
(('0', '1', '2', '3', '4'), (5, 2))
"""

from __future__ import annotations

import numpy as np

__all__ = ["LAYOUTS", "OBJECT_POSITIONS", "object_position", "object_positions"]


def _frozen(pairs) -> dict:
    out = {}
    for name, xy in pairs:
        a = np.array(xy, dtype=float)
        a.setflags(write=False)
        out[name] = a
    return out


#: Layout name -> {position name -> (x, y) [m]} (read-only arrays).
OBJECT_POSITIONS: dict[str, dict[str, np.ndarray]] = {
    "tani2008_exp1": _frozen(
        [("left", (0.16, 0.04)), ("centre", (0.16, 0.0)), ("right", (0.16, -0.04))]
        + [(f"left+{k}", (0.16, round(0.04 + 0.01 * k, 10))) for k in range(1, 6)]
    ),
    "tani2008_exp2": _frozen(
        [
            (str(i), (x, y))
            for i, (x, y) in enumerate(
                [(0.15, 0.03), (0.15, 0.0), (0.15, -0.03), (0.19, 0.03), (0.19, 0.0), (0.19, -0.03)]
            )
        ]
        + [("6", (0.17, 0.015)), ("7", (0.17, -0.015)), ("8", (0.21, 0.0))]
    ),
    "tani2014_mtrnn": _frozen([(str(i), (0.16, round(0.04 - 0.02 * i, 10))) for i in range(5)]),
    "tani2014_chaos": _frozen(
        [("left", (0.16, 0.10)), ("centre", (0.16, 0.0)), ("right", (0.16, -0.10))]
    ),
}

#: The layouts' names.
LAYOUTS = tuple(OBJECT_POSITIONS)


def _layout(layout: str) -> dict:
    if not isinstance(layout, str) or layout not in OBJECT_POSITIONS:
        raise ValueError(f"unknown layout {layout!r}: expected one of {LAYOUTS}")
    return OBJECT_POSITIONS[layout]


def object_position(name, *, layout: str = "tani2008_exp1") -> np.ndarray:
    """The ``(x, y)`` [m] of a named position, shape (2,) (a copy).

    Parameters
    ----------
    name : str or int
        A position of the layout (numbered positions may be given as int).
    layout : str
        One of ``LAYOUTS`` (see the module's table).
    """
    pos = _layout(layout)
    key = str(name) if isinstance(name, (int, np.integer)) and not isinstance(name, bool) else name
    if key not in pos:
        raise ValueError(
            f"unknown position {name!r} in layout {layout!r}: expected one of {tuple(pos)}"
        )
    return pos[key].copy()


def object_positions(layout: str = "tani2008_exp1", names=None) -> tuple[tuple, np.ndarray]:
    """Names and coordinates of several positions of a layout.

    Parameters
    ----------
    layout : str
    names : sequence, optional
        Which positions, in this order (default: all of the layout, in its order).

    Returns
    -------
    names : tuple of str
    xy : ndarray, shape (n, 2)
        Ready for ``demonstrations(..., object_xy=xy)`` with ``n`` demonstrations.
    """
    pos = _layout(layout)
    names = tuple(pos) if names is None else tuple(names)
    xy = np.array([object_position(n, layout=layout) for n in names]).reshape(-1, 2)
    return tuple(str(n) for n in names), xy
