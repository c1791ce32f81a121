"""Digit-writing demonstrations 0–9: the stand-in for the iCub recordings of Droniou et al. (2014).

Droniou, Ivaldi & Sigaud (2014) recorded a person moving the iCub's arm to write the digits 0–9,
76 times each, at about 100 Hz, with the start point as the origin and a third coordinate for
the pen lifts. Those recordings are not public. This module writes the same kind of data from
the single-stroke Hershey font ``futural`` (PyPI ``Hershey-Fonts``, MIT):

1. the digit's polylines (the font's y axis points down: we flip it) are scaled to a box of
   12 cm height and 8 cm width (the font's digit cell is 21 × 14 units, the same 3 : 2 ratio);
2. per demonstration, a random *variation* deforms the shape: overall scale, horizontal shear,
   a small rotation and a smooth noise field (a few random Gaussian bumps, smooth in space);
3. the path is cut into *movements* at its sharp corners (turning angle above
   ``corner_deg``), at stroke ends and around a pen lift; each movement runs a minimum-jerk
   profile along its arc length (Flash & Hogan 1985, :mod:`seqbook.tasks.minjerk`), with a
   duration that grows with its length (``duration ∝ length^speed_exponent``, our choice:
   the two-thirds-power-like slowing of short, curved strokes); consecutive movements overlap
   by ``overlap`` (:data:`OVERLAP`, our choice) and add up, as superposed submovements (Flash &
   Henis 1991), so that the pen slows down at a corner without stopping there — a hand does not
   come to rest at every corner, and a network that must restart from rest in closed loop can
   stall there (chapter 12);
4. a pen lift (digits 4 and 7 in this font) is a 3-D movement: the pen rises to ``lift`` [m]
   while it travels to the next stroke's start and comes down there (z = 0 while writing);
5. the whole is sampled at 100 Hz and translated so that it starts at the origin.

Everything that the paper leaves open (sizes of the variations, the writing speed, the corner
angle, the lift height) is a documented parameter marked *our choice*.

Examples
--------
>>> import numpy as np
>>> from seqbook.tasks.digits import digit_demos
>>> d = digit_demos(n_per_digit=2, digits=[1, 7], rng=np.random.default_rng(0))
>>> d.x.shape[0], d.x.shape[2], d.labels.tolist()
(4, 3, [1, 1, 7, 7])
>>> bool(np.allclose(d.x[:, 0], 0.0))  # every demonstration starts at the origin
True
>>> bool(d.x[2:, :, 2].max() > 0.005) and bool(d.x[:2, :, 2].max() == 0.0)  # 7 lifts the pen
True
"""

from __future__ import annotations

from functools import lru_cache
from typing import NamedTuple

import numpy as np

from seqbook._checks import check_generator, check_int, check_scalar
from seqbook.tasks.minjerk import minjerk_profile

__all__ = [
    "BOX",
    "DEFAULT_VARIATION",
    "DIGITS",
    "DT",
    "DigitDemos",
    "N_PAPER",
    "OVERLAP",
    "Variation",
    "digit_demos",
    "digit_path",
    "digit_strokes",
    "pad_paths",
    "write_path",
]

#: the ten classes
DIGITS = tuple(range(10))
#: sampling period [s] (the paper's ~100 Hz)
DT = 0.01
#: (height, width) of the digit box [m]
BOX = (0.12, 0.08)
#: demonstrations per digit in the paper
N_PAPER = 76
#: overlap of consecutive minimum-jerk movements (our choice, see :func:`write_path`): at a
#: right-angle corner the speed falls to about a third of its peak instead of to 0
OVERLAP = 0.3
_FONT = "futural"
_CELL = (21.0, 14.0)  # the font's digit cell: y from -12 to 9, x from 3 to 17


class Variation(NamedTuple):
    """Sizes of the per-demonstration variation (all our choice; the paper's data are human).

    Attributes
    ----------
    scale : float
        Standard deviation of the log of the overall size factor.
    shear : float
        Standard deviation of the horizontal shear ``x += shear · y``.
    rotation : float
        Standard deviation of the rotation [rad].
    noise : float
        Amplitude [m] of the smooth deformation field.
    noise_width : float
        Width [m] of its Gaussian bumps (the larger, the smoother).
    duration : float
        Standard deviation of the log of the writing-time factor.
    """

    scale: float = 0.08
    shear: float = 0.12
    rotation: float = np.deg2rad(5.0)
    noise: float = 0.003
    noise_width: float = 0.03
    duration: float = 0.1


DEFAULT_VARIATION = Variation()
NO_VARIATION = Variation(0.0, 0.0, 0.0, 0.0, 0.03, 0.0)


class DigitDemos(NamedTuple):
    """A padded batch of writing demonstrations.

    Attributes
    ----------
    x : ndarray, shape (n, T, 3)
        Pen position ``(x, y, z)`` [m] at 100 Hz, starting at the origin; ``z > 0`` while the
        pen is lifted. Rows shorter than ``T`` hold their last point (the pen at rest).
    xd : ndarray, shape (n, T, 3)
        Velocity [m/s]: central differences of ``x`` (0 in the padding).
    lengths : ndarray of int, shape (n,)
        Number of real samples of each row.
    labels : ndarray of int, shape (n,)
        The digit of each row.
    dt : float
        Sampling period [s].
    """

    x: np.ndarray
    xd: np.ndarray
    lengths: np.ndarray
    labels: np.ndarray
    dt: float

    @property
    def mask(self) -> np.ndarray:
        """(n, T) 1 on real samples, 0 on the padding."""
        T = self.x.shape[1]
        return (np.arange(T)[None, :] < self.lengths[:, None]).astype(float)

    def paths(self) -> list[np.ndarray]:
        """The rows without their padding, a list of (T_i, 3) arrays."""
        return [self.x[i, : self.lengths[i]] for i in range(self.x.shape[0])]


def _check_digit(digit) -> int:
    if isinstance(digit, (bool, np.bool_)) or not isinstance(digit, (int, np.integer)):
        raise TypeError(f"digit must be an integer 0-9, got {type(digit).__name__} {digit!r}")
    if not 0 <= int(digit) <= 9:
        raise ValueError(f"digit must be an integer 0-9, got {digit}")
    return int(digit)


@lru_cache(maxsize=1)
def _font():
    from HersheyFonts import HersheyFonts

    font = HersheyFonts()
    font.load_default_font(_FONT)
    return font


def digit_strokes(digit: int) -> list[np.ndarray]:
    """The font's strokes of ``digit`` in metres, y up, inside the 12 × 8 cm box.

    Returns
    -------
    list of ndarray, shape (k_i, 2)
        One polyline per pen-down stroke, in the order the font draws them (origin: the
        lower left corner of the box).
    """
    digit = _check_digit(digit)
    s = BOX[0] / _CELL[0]  # metres per font unit (the same for x and y)
    out = []
    for stroke in _font().strokes_for_text(str(digit)):
        p = np.asarray(stroke, dtype=float)
        out.append(np.stack([(p[:, 0] - 3.0) * s, (9.0 - p[:, 1]) * s], axis=1))
    return out


def _deform(strokes, var: Variation, rng) -> list[np.ndarray]:
    """Scale, shear, rotate and smoothly perturb the strokes (about the box centre)."""
    centre = np.array([BOX[1] / 2, BOX[0] / 2])
    scale = np.exp(var.scale * rng.standard_normal())
    shear = var.shear * rng.standard_normal()
    angle = var.rotation * rng.standard_normal()
    c, s = np.cos(angle), np.sin(angle)
    A = scale * np.array([[c, -s], [s, c]]) @ np.array([[1.0, shear], [0.0, 1.0]])
    n_bumps = 6
    centres = centre + rng.uniform(-0.5, 0.5, size=(n_bumps, 2)) * np.array([BOX[1], BOX[0]])
    amps = var.noise * rng.standard_normal((n_bumps, 2))
    out = []
    for p in strokes:
        q = p - centre
        # a smooth displacement field: a sum of Gaussian bumps (our choice of noise model)
        d2 = ((p[:, None, :] - centres[None]) ** 2).sum(-1) / var.noise_width**2
        field = np.exp(-0.5 * d2) @ amps
        out.append(centre + q @ A.T + field)
    return out


def _densify(poly: np.ndarray, step: float) -> np.ndarray:
    """Points along a polyline at most ``step`` apart (its vertices kept)."""
    pts = [poly[:1]]
    for a, b in zip(poly[:-1], poly[1:], strict=True):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        pts.append(a + (b - a) * (np.arange(1, k + 1) / k)[:, None])
    return np.concatenate(pts)


def _split_at_corners(poly: np.ndarray, corner_deg: float) -> list[np.ndarray]:
    """Cut a polyline at the vertices where the direction turns by more than ``corner_deg``."""
    seg = np.diff(poly, axis=0)
    keep = np.linalg.norm(seg, axis=1) > 0
    poly = np.concatenate([poly[:1], poly[1:][keep]])
    if poly.shape[0] < 3:
        return [poly]
    d = np.diff(poly, axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    cosang = np.clip((d[:-1] * d[1:]).sum(1), -1.0, 1.0)
    cuts = np.flatnonzero(np.degrees(np.arccos(cosang)) > corner_deg) + 1
    bounds = [0, *cuts.tolist(), poly.shape[0] - 1]
    return [poly[a : b + 1] for a, b in zip(bounds[:-1], bounds[1:], strict=True) if b > a]


def digit_path(
    digit: int,
    *,
    variation: Variation = NO_VARIATION,
    rng: np.random.Generator | None = None,
    lift: float = 0.01,
    corner_deg: float = 60.0,
) -> list[tuple[np.ndarray, bool]]:
    """The geometric path of one demonstration: movements as dense 3-D polylines.

    Returns
    -------
    list of (ndarray (k, 3), bool)
        The movements in order, each with ``True`` when it is a pen lift. Consecutive movements
        share their end points.
    """
    strokes = digit_strokes(digit)
    if variation != NO_VARIATION:
        rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
        strokes = _deform(strokes, variation, rng)
    step = 5e-4
    moves: list[tuple[np.ndarray, bool]] = []
    for i, stroke in enumerate(strokes):
        if i > 0:  # pen lift from the previous stroke's end to this stroke's start
            a, b = strokes[i - 1][-1], stroke[0]
            k = max(8, int(np.ceil(np.linalg.norm(b - a) / step)))
            u = np.linspace(0.0, 1.0, k + 1)
            xy = a + (b - a) * u[:, None]
            z = lift * np.sin(np.pi * u)  # up and down again, smooth at both ends
            moves.append((np.column_stack([xy, z]), True))
        for piece in _split_at_corners(stroke, corner_deg):
            dense = _densify(piece, step)
            moves.append((np.column_stack([dense, np.zeros(len(dense))]), False))
    return moves


def write_path(
    moves,
    *,
    speed: float = 0.12,
    speed_exponent: float = 0.6,
    dt: float = DT,
    time_factor: float = 1.0,
    overlap: float = OVERLAP,
) -> tuple[np.ndarray, np.ndarray]:
    """Time a path with one minimum-jerk movement per piece and sample it every ``dt``.

    Consecutive movements overlap in time and their displacements add (superposed
    submovements, Flash & Henis 1991): the next movement starts before the last one has
    ended, so the pen slows down at a corner or a pen lift but does not stop there, and the
    corner is slightly rounded. ``overlap=0`` gives rest-to-rest movements.

    Parameters
    ----------
    moves : list of (ndarray (k, 3), bool)
        From :func:`digit_path`.
    speed : float
        Mean speed [m/s] of a 5 cm movement (our choice: a relaxed hand writing 12 cm digits).
    speed_exponent : float
        A movement of length L lasts ``(0.05 / speed) (L / 0.05)^speed_exponent`` seconds
        (our choice; < 1 makes short pieces slower, as in human writing).
    dt : float
        Sampling period [s].
    time_factor : float
        Multiplies every duration (per-demonstration tempo).
    overlap : float in [0, 0.5]
        Fraction of the shorter of two consecutive movements during which both run
        (:data:`OVERLAP`, our choice).

    Returns
    -------
    x, xd : ndarray, shape (T, 3)
        Positions [m] at ``t = 0, dt, …`` (the last sample is the end) and their central
        differences [m/s].
    """
    speed = check_scalar("speed", speed, minimum=0.0, min_inclusive=False)
    dt = check_scalar("dt", dt, minimum=0.0, min_inclusive=False)
    overlap = check_scalar("overlap", overlap, minimum=0.0, maximum=0.5)
    pieces, durations = [], []
    for pts, _ in moves:
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        L = s[-1]
        if L <= 0:
            continue
        pieces.append((pts, s))
        durations.append(time_factor * (0.05 / speed) * (L / 0.05) ** speed_exponent)
    if not pieces:
        raise ValueError("moves must hold at least one movement of non-zero length")
    # movement j starts when movement j-1 has `overlap` of the shorter of the two left to run
    starts = np.zeros(len(durations))
    for j in range(1, len(durations)):
        shorter = min(durations[j - 1], durations[j])
        starts[j] = starts[j - 1] + durations[j - 1] - overlap * shorter
    T_total = float(np.max(starts + np.array(durations)))
    t = np.arange(int(np.floor(T_total / dt)) + 1) * dt
    x = np.tile(pieces[0][0][0], (t.size, 1)).astype(float)
    for j, ((pts, s), dur) in enumerate(zip(pieces, durations, strict=True)):
        tau = np.clip((t - starts[j]) / dur, 0.0, 1.0)
        arc = minjerk_profile(tau)[0] * s[-1]  # arc length travelled (Flash & Hogan 1985)
        for d in range(3):  # superposed: each movement adds its own displacement
            x[:, d] += np.interp(arc, s, pts[:, d]) - pts[0, d]
    xd = np.gradient(x, dt, axis=0) if t.size > 1 else np.zeros_like(x)
    x -= x[0]
    return x, xd


def pad_paths(paths, velocities=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Stack paths of different lengths: ``(x (n, T, d), xd (n, T, d), lengths (n,))``.

    The padding repeats each path's last point, with zero velocity (the pen at rest).
    """
    lengths = np.array([len(p) for p in paths], dtype=int)
    T, d = int(lengths.max()), paths[0].shape[1]
    x = np.empty((len(paths), T, d))
    xd = np.zeros((len(paths), T, d))
    for i, p in enumerate(paths):
        x[i, : len(p)] = p
        x[i, len(p) :] = p[-1]
        if velocities is not None:
            xd[i, : len(p)] = velocities[i]
    return x, xd, lengths


def digit_demos(
    n_per_digit: int = N_PAPER,
    *,
    digits=DIGITS,
    variation: Variation = DEFAULT_VARIATION,
    rotation: float | np.ndarray = 0.0,
    rng: np.random.Generator | None = None,
    speed: float = 0.12,
    lift: float = 0.01,
    dt: float = DT,
    overlap: float = OVERLAP,
) -> DigitDemos:
    """``n_per_digit`` writing demonstrations of each digit, padded into one batch.

    Parameters
    ----------
    n_per_digit : int
        Demonstrations per digit (the paper: 76, :data:`N_PAPER`).
    digits : sequence of int
        Which digits (default 0–9); rows are grouped by digit in this order.
    variation : Variation
        Sizes of the per-demonstration variation (:data:`DEFAULT_VARIATION`; ``NO_VARIATION``
        gives the clean font shape every time).
    rotation : float or array (n_rows,)
        Rotation Θ [rad] of the whole written path about its start point (the paper's
        parametrised actions, Fig. 6), one value or one per row.
    rng : numpy.random.Generator
        Source of the variation (default: seed 0).
    speed, lift, dt, overlap
        See :func:`write_path` and :func:`digit_path` (our choices).

    Returns
    -------
    DigitDemos
    """
    n_per_digit = check_int("n_per_digit", n_per_digit)
    digits = [_check_digit(d) for d in np.atleast_1d(np.asarray(digits)).tolist()]
    if not digits:
        raise ValueError("digits must name at least one digit 0-9")
    if not isinstance(variation, Variation):
        raise TypeError(f"variation must be a Variation, got {type(variation).__name__}")
    rng = check_generator("rng", rng if rng is not None else np.random.default_rng(0))
    n = n_per_digit * len(digits)
    theta = np.asarray(rotation, dtype=float)
    if theta.ndim == 0:
        theta = np.full(n, float(theta))
    if theta.shape != (n,) or not np.all(np.isfinite(theta)):
        raise ValueError(
            f"rotation must be a finite number or {n} numbers (one per row), got shape "
            f"{theta.shape}"
        )
    paths, vels, labels = [], [], []
    row = 0
    for d in digits:
        for _ in range(n_per_digit):
            moves = digit_path(d, variation=variation, rng=rng, lift=lift)
            factor = float(np.exp(variation.duration * rng.standard_normal()))
            x, xd = write_path(moves, speed=speed, dt=dt, time_factor=factor, overlap=overlap)
            c, s = np.cos(theta[row]), np.sin(theta[row])
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            paths.append(x @ R.T)
            vels.append(xd @ R.T)
            labels.append(d)
            row += 1
    x, xd, lengths = pad_paths(paths, vels)
    return DigitDemos(x, xd, lengths, np.array(labels, dtype=int), float(dt))
