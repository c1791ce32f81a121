"""Reproduced experiments: one module per paper experiment, each with ``run(scale, seed) -> Result``.

A module ``seqbook.experiments.<name>`` defines

- ``DESCRIPTION``: one line for ``python -m seqbook list``;
- ``run(scale="book", seed=0, progress=True) -> Result``.

Add a new experiment by adding its module name to ``EXPERIMENTS``.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: experiment module names, in book order
EXPERIMENTS: tuple[str, ...] = (
    "logistic_lyapunov",  # chapter 00
    "araujo2002",  # chapters 01-02
    "bptt_basics",  # chapter 03
    "attractors_chaos",  # chapter 04
)


def claim(statement: str, paper: Any, ours: Any, holds: bool) -> dict:
    """One comparison with the paper: ``{"claim", "paper", "ours", "holds"}``.

    ``holds`` is the outcome of a check the experiment computed; it is stored as given.
    """
    return {"claim": str(statement), "paper": paper, "ours": ours, "holds": bool(holds)}


@dataclass
class Result:
    """What an experiment returns.

    Attributes
    ----------
    metrics : dict[str, float | int | bool | list]
        Named numbers (flat): what the CLI prints and tests read.
    claims : list of dict
        ``{"claim", "paper", "ours", "holds"}``, one per statement of the paper.
    arrays : dict[str, ndarray]
        Data for figures (trajectories, curves, ...).
    """

    metrics: dict[str, Any] = field(default_factory=dict)
    claims: list[dict] = field(default_factory=list)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)

    def add_claim(self, statement: str, paper: Any, ours: Any, holds: bool) -> None:
        self.claims.append(claim(statement, paper, ours, holds))

    @property
    def all_hold(self) -> bool:
        return all(c["holds"] for c in self.claims)

    def claims_table(self):
        """The claims as a pandas-free table: an HTML object in a notebook, text elsewhere."""
        from seqbook.viz.tables import claims_table

        return claims_table(self.claims)

    def to_json_dict(self) -> dict:
        """Metrics and claims as plain JSON types (numpy scalars and arrays converted)."""
        return {"metrics": jsonable(self.metrics), "claims": jsonable(self.claims)}


def jsonable(x: Any) -> Any:
    """Convert numpy scalars/arrays (nested in dicts, lists, tuples) to JSON-compatible types.

    Non-finite floats become the strings ``"nan"``, ``"inf"``, ``"-inf"`` (JSON has no such
    numbers).
    """
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        f = float(x)
        if math.isnan(f):
            return "nan"
        if math.isinf(f):
            return "inf" if f > 0 else "-inf"
        return f
    if x is None or isinstance(x, str):
        return x
    return str(x)


def get(name: str):
    """Import and return the experiment module ``name``; unknown names raise ``ValueError``."""
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: expected one of {', '.join(EXPERIMENTS)}")
    return importlib.import_module(f"seqbook.experiments.{name}")


def run(name: str, scale: str | None = None, seed: int = 0, progress: bool = True) -> Result:
    """Run experiment ``name`` at ``scale`` (default: ``seqbook.config.scale()``)."""
    from seqbook import config

    scale = config.check_scale(scale) if scale is not None else config.scale()
    return get(name).run(scale=scale, seed=seed, progress=progress)
