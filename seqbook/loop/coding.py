"""Kohonen-map coding of the humanoid's sensation: the MTRNN's input and output adapters.

In Yamashita & Tani (2008) and Tani (2014, §III-C) the humanoid's sensation is not given to the
network as numbers but as two sparse population codes: the 2 camera-head angles that track the
object ("vision") through a 6×6 Kohonen map, the 8 arm joints ("proprioception") through an 8×8
map. The network's softmax output groups predict both codes for the next step; the predicted
proprioception, decoded (``Σ y_i k_i``), is the arm's joint target.

:class:`SOMCoding` holds the two frozen maps (:class:`seqbook.nn.som.KohonenMap`) and is the
pair of adapters :class:`seqbook.loop.ModelAgent` takes:

=====================  ==============================================  ======================
adapter                from                                            to
=====================  ==============================================  ======================
``to_input(s)``        sensation (B, 10): head pan, tilt, 8 arm joints  code (B, 36 + 64)
                       (scaled to [0, 1], ``HumanoidEnv``)
``to_command(y)``      prediction (B, 36 + 64), two softmax groups     arm joint targets
                                                                       (B, 8) [rad]
=====================  ==============================================  ======================

``nn/`` knows no robot; this module is where the map meets the humanoid's sensation.

Example
-------
>>> import numpy as np
>>> from seqbook.robots.humanoid import HumanoidWorld
>>> from seqbook.loop import run
>>> rng = np.random.default_rng(0)
>>> s = HumanoidWorld(1).sense()                                   # (1, 10) at home
>>> demo = s + 0.05 * rng.standard_normal((200, 10))               # sensations to map
>>> coding = SOMCoding.fit(demo, rng=rng, n_epochs=20)
>>> coding
SOMCoding(vision 6x6, proprio 8x8, sigma=(0.01, 0.01))
>>> x = coding.to_input(s)
>>> x.shape, bool(np.allclose(x[:, :36].sum(-1), 1) and np.allclose(x[:, 36:].sum(-1), 1))
((1, 100), True)
>>> coding.to_command(x).shape                                     # joint targets [rad]
(1, 8)
"""

from __future__ import annotations

import numpy as np

from seqbook._checks import check_finite_array, check_generator, check_positive
from seqbook.io import Checkpointable
from seqbook.nn.som import KohonenMap

__all__ = ["N_PROPRIO", "N_VISION", "SOMCoding"]

#: Vision dims of the humanoid's sensation (head pan and tilt, scaled).
N_VISION = 2
#: Proprioceptive dims (the 8 arm joints, scaled).
N_PROPRIO = 8


def _sigmas(sigma) -> tuple[float, float]:
    if isinstance(sigma, (int, float, np.integer, np.floating)) and not isinstance(sigma, bool):
        sigma = (sigma, sigma)
    try:
        sv, sp = sigma
    except (TypeError, ValueError):
        raise ValueError(
            f"sigma must be a number or a (vision, proprio) pair, got {sigma!r}"
        ) from None
    return check_positive("sigma[0] (vision)", sv), check_positive("sigma[1] (proprio)", sp)


class SOMCoding(Checkpointable):
    """The humanoid's sensation as two softmax population codes, and back.

    Parameters
    ----------
    vision : KohonenMap
        A map of dim 2 (head pan and tilt; paper 6×6).
    proprio : KohonenMap
        A map of dim 8 (arm joints; paper 8×8).
    sigma : float or (float, float)
        Softmax temperature of each code (paper ≈ 0.01; our choice: the same for both maps).
    clip : bool
        Clip decoded joint targets to the joint limits (see :func:`seqbook.loop.arm_targets`).

    Attributes
    ----------
    out_groups : list of (name, size, "softmax")
        The MTRNN's output groups, ``[("vision", 36, "softmax"), ("proprio", 64, "softmax")]``.
    input_groups : dict
        Input dims of each code (for :func:`seqbook.loop.cut_sense`).
    n_code : int
        Width of the code, ``vision.n_cells + proprio.n_cells``.
    """

    def __init__(self, vision: KohonenMap, proprio: KohonenMap, *, sigma=0.01, clip: bool = True):
        for name, m, dim in (("vision", vision, N_VISION), ("proprio", proprio, N_PROPRIO)):
            if not isinstance(m, KohonenMap):
                raise TypeError(f"{name} must be a KohonenMap, got {type(m).__name__}")
            if m.dim != dim:
                raise ValueError(f"the {name} map must code {dim}-D vectors, got dim={m.dim}")
        self.vision, self.proprio = vision, proprio
        self.sigma = _sigmas(sigma)
        self.clip = bool(clip)
        nv = vision.n_cells
        self.n_code = nv + proprio.n_cells
        self.out_groups = [("vision", nv, "softmax"), ("proprio", proprio.n_cells, "softmax")]
        self.input_groups = {"vision": np.arange(nv), "proprio": np.arange(nv, self.n_code)}

    # ------------------------------------------------------------------ building
    @classmethod
    def fit(
        cls,
        sense,
        *,
        rng: np.random.Generator,
        n_epochs: int = 60,
        shapes=((6, 6), (8, 8)),
        rate=(0.5, 0.02),
        width=None,
        sigma=0.01,
        clip: bool = True,
    ) -> SOMCoding:
        """Train both maps on sensations ``sense`` (..., 10) and freeze them in a coding.

        Parameters
        ----------
        sense : array_like, shape (..., 10)
            Scaled sensations (e.g. ``demos.sense`` of a tutor, (B, T, 10)).
        rng : numpy.random.Generator
        n_epochs, rate, width
            For :meth:`KohonenMap.fit` (one batch update per epoch).
        shapes : ((rows, cols), (rows, cols))
            Vision and proprioception lattices (paper: 6×6 and 8×8).
        sigma, clip
            As for the constructor.
        """
        rng = check_generator("rng", rng)
        S = cls._check_sense(sense)
        vis = KohonenMap(shapes[0], N_VISION, rng=rng)
        pro = KohonenMap(shapes[1], N_PROPRIO, rng=rng)
        vis.fit(S[..., :N_VISION], n_epochs=n_epochs, rate=rate, width=width)
        pro.fit(S[..., N_VISION:], n_epochs=n_epochs, rate=rate, width=width)
        return cls(vis, pro, sigma=sigma, clip=clip)

    @staticmethod
    def _check_sense(sense, name: str = "sensation") -> np.ndarray:
        S = check_finite_array(name, sense, dtype=float)
        n = N_VISION + N_PROPRIO
        if S.ndim == 0 or S.shape[-1] != n:
            raise ValueError(
                f"{name} must have shape (..., {n}) (head pan, tilt and 8 arm joints, scaled: "
                f"HumanoidEnv with sense='joints'), got shape {S.shape}"
            )
        return S

    # ------------------------------------------------------------------ coding
    def encode(self, sense) -> np.ndarray:
        """Sensations (..., 10) → codes (..., n_code): ``[vision code, proprio code]``."""
        S = self._check_sense(sense)
        qv = self.vision.encode(S[..., :N_VISION], sigma=self.sigma[0])
        qp = self.proprio.encode(S[..., N_VISION:], sigma=self.sigma[1])
        return np.concatenate([qv, qp], axis=-1)

    def _check_code(self, y, name: str = "y") -> np.ndarray:
        y = check_finite_array(name, y, dtype=float)
        if y.ndim == 0 or y.shape[-1] != self.n_code:
            raise ValueError(
                f"{name} must have shape (..., {self.n_code}) (vision {self.vision.n_cells} + "
                f"proprio {self.proprio.n_cells} cells), got shape {y.shape}"
            )
        return y

    def decode(self, y) -> np.ndarray:
        """Codes (..., n_code) → scaled sensations (..., 10) (``Σ y_i k_i`` per map)."""
        y = self._check_code(y)
        nv = self.vision.n_cells
        return np.concatenate(
            [self.vision.decode(y[..., :nv]), self.proprio.decode(y[..., nv:])], axis=-1
        )

    def to_input(self, sensation) -> np.ndarray:
        """The agent's input adapter: sensation (B, 10) → code (B, n_code)."""
        return self.encode(sensation)

    def to_command(self, y) -> np.ndarray:
        """The agent's output adapter: predicted code (B, n_code) → arm joint targets (B, 8)."""
        from seqbook.loop.agents import arm_targets

        y = self._check_code(y)
        s = self.proprio.decode(y[..., self.vision.n_cells :])
        return arm_targets(s, clip=self.clip)

    def agent(self, model, **kwargs):
        """A :class:`seqbook.loop.ModelAgent` of ``model`` with these adapters.

        ``model`` must read and predict the code (``n_in = n_out = n_code``); ``kwargs`` go to
        the agent (``index``, ``c0``, ``mix``, ``record_states``, ...).
        """
        from seqbook.loop.agents import ModelAgent

        n_in, n_out = int(model.n_in), int(getattr(model, "n_out", model.n_in))
        if n_in != self.n_code or n_out != self.n_code:
            raise ValueError(
                f"the model must read and predict the {self.n_code}-cell code, got n_in={n_in}, "
                f"n_out={n_out}"
            )
        kwargs.setdefault("input_groups", self.input_groups)
        kwargs.setdefault("name", "mtrnn")
        return ModelAgent(model, self.to_input, self.to_command, **kwargs)

    def reconstruction_error(self, sense) -> np.ndarray:
        """RMS error (vision, proprio) of ``decode(encode(sense))`` against ``sense``, shape (2,)."""
        S = self._check_sense(sense)
        err = self.decode(self.encode(S)) - S
        return np.sqrt([np.mean(err[..., :N_VISION] ** 2), np.mean(err[..., N_VISION:] ** 2)])

    # ------------------------------------------------------------------ checkpoints
    def to_checkpoint(self):
        return (
            {
                "vision": self.vision.prototypes,
                "proprio": self.proprio.prototypes,
            },
            {
                "vision_shape": list(self.vision.shape),
                "proprio_shape": list(self.proprio.shape),
                "sigma": list(self.sigma),
                "clip": self.clip,
            },
        )

    @classmethod
    def from_checkpoint(cls, arrays, meta):
        cls.check_checkpoint_class(meta)
        maps = []
        for name, dim in (("vision", N_VISION), ("proprio", N_PROPRIO)):
            m = KohonenMap(tuple(meta[f"{name}_shape"]), dim, rng=np.random.default_rng(0))
            if arrays[name].shape != m.prototypes.shape:
                raise ValueError(
                    f"checkpoint {name} prototypes have shape {arrays[name].shape}, expected "
                    f"{m.prototypes.shape}"
                )
            m.prototypes = np.array(arrays[name], dtype=float)
            maps.append(m)
        return cls(*maps, sigma=tuple(meta["sigma"]), clip=bool(meta["clip"]))

    def __repr__(self) -> str:
        v, p = self.vision.shape, self.proprio.shape
        return (
            f"SOMCoding(vision {v[0]}x{v[1]}, proprio {p[0]}x{p[1]}, "
            f"sigma=({self.sigma[0]:g}, {self.sigma[1]:g}))"
        )
