"""Reproduced experiments: one module per paper experiment, each with ``run(scale, seed) -> Result``.

A module ``seqbook.experiments.<name>`` defines

- ``DESCRIPTION``: one line for ``python -m seqbook list``;
- ``METRICS: tuple[str, ...]``: the keys of ``Result.metrics`` that ``run`` returns;
- ``CLAIMS: tuple[str, ...]``: the ids of the claims that ``run`` makes, in table order;
- ``run(scale="book", seed=0, progress=True) -> Result`` (an experiment that sweeps seeds also
  takes ``*, jobs=1, scheduler=None, cache_dir=None``).

``check_declared(module, result)`` checks that a result carries exactly the declared metrics and
claims; the tests call it for every experiment.

A claim is one comparison with the paper, a dict with the keys

- ``id``: a short name that chapters and tests use (``result.claim("crossing")``), never the
  English sentence;
- ``claim``: the statement, in the book's words;
- ``paper``: the paper's number or statement; ``ours``: what was measured;
- ``holds``: the outcome of ``criterion``, stored as computed (a claim that does not hold is
  reported as not holding);
- ``source``: where the paper says it ("Araújo & Barreto 2002, §III-3, Fig. 8"), or
  ``"ours — not in the paper"`` for the book's own checks;
- ``criterion``: the rule that decided ``holds`` ("slope(K=5) > 2 × slope(K=1)").

Add a new experiment by adding its module name to ``EXPERIMENTS``.
"""

from __future__ import annotations

import importlib
import inspect
import math
import os
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: experiment module names, in book order
EXPERIMENTS: tuple[str, ...] = (
    "logistic_lyapunov",  # chapter 00
    "araujo2002",  # chapters 01-02
    "bptt_basics",  # chapter 03
    "attractors_chaos",  # chapter 04
    "tani2008_goals",  # chapter 05
    "tani2008_experts",  # chapter 06
    "paine2005_evolution",  # chapter 07
    "tani2014_rnnpb",  # chapter 08
    "tani2014_language",  # chapter 09
    "tani2014_mtrnn",  # chapter 10
    "tani2014_chaos",  # chapter 11
    "droniou2014",  # chapter 12
    "comparison",  # chapter 13
)


#: the keys of a claim dict, in table order
CLAIM_KEYS: tuple[str, ...] = ("id", "claim", "paper", "ours", "holds", "source", "criterion")
#: what ``source`` says for the book's own checks
OURS = "ours — not in the paper"
_ID = re.compile(r"^[a-z][a-z0-9_]*$")


def _plain(v: Any) -> Any:
    """Numpy scalars and arrays (also inside lists, tuples, dicts) as Python numbers and lists."""
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    if isinstance(v, np.ndarray):
        return _plain(v.tolist())
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, np.floating):
        return float(v)
    return v


def claim(
    statement: str,
    paper: Any,
    ours: Any,
    holds: bool,
    *,
    id: str,  # noqa: A002 - the interface's name
    source: str,
    criterion: str,
) -> dict:
    """One comparison with the paper, a dict with the keys of ``CLAIM_KEYS``.

    Parameters
    ----------
    statement : str
        The claim in the book's words.
    paper, ours : number, list of numbers or str
        The paper's value and ours (numbers stay numbers; numpy values become Python ones).
    holds : bool
        The outcome of ``criterion``; stored as given.
    id : str
        Lower-case identifier (``[a-z][a-z0-9_]*``) by which chapters and tests find the claim.
    source : str
        The paper's section / figure / table, or ``OURS`` (``"ours — not in the paper"``).
    criterion : str
        The rule that decided ``holds``.
    """
    for name, v in (("id", id), ("source", source), ("criterion", criterion)):
        if not isinstance(v, str) or not v.strip():
            raise TypeError(f"claim {statement!r}: {name} must be a non-empty str, got {v!r}")
    if not _ID.match(id):
        raise ValueError(f"claim id must match [a-z][a-z0-9_]*, got {id!r}")
    if not isinstance(holds, (bool, np.bool_, int, np.integer)):
        raise TypeError(f"claim {statement!r}: holds must be a bool, got {type(holds).__name__}")
    return {
        "id": id,
        "claim": str(statement),
        "paper": _plain(paper),
        "ours": _plain(ours),
        "holds": bool(holds),
        "source": source,
        "criterion": criterion,
    }


@dataclass
class Result:
    """What an experiment returns.

    Attributes
    ----------
    metrics : dict[str, float | int | bool | list]
        Named numbers (flat): what the CLI prints and tests read.
    claims : list of dict
        ``{"id", "claim", "paper", "ours", "holds", "source", "criterion"}``, one per
        statement (see the module docstring); ``claim(id)`` finds one.
    arrays : dict[str, ndarray]
        Data for figures (trajectories, curves, ...).
    """

    metrics: dict[str, Any] = field(default_factory=dict)
    claims: list[dict] = field(default_factory=list)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)

    def add_claim(
        self,
        statement: str,
        paper: Any,
        ours: Any,
        holds: bool,
        *,
        id: str,  # noqa: A002 - the interface's name
        source: str,
        criterion: str,
    ) -> dict:
        """Append a claim (see ``claim``) and return it; a repeated id raises ``ValueError``."""
        c = claim(statement, paper, ours, holds, id=id, source=source, criterion=criterion)
        if any(o["id"] == id for o in self.claims):
            raise ValueError(f"claim id {id!r} is already used in this result")
        self.claims.append(c)
        return c

    def claim(self, id: str) -> dict:  # noqa: A002 - the interface's name
        """The claim with this id; an unknown id raises ``KeyError`` naming the known ones."""
        for c in self.claims:
            if c["id"] == id:
                return c
        known = ", ".join(str(c["id"]) for c in self.claims) or "(no claims)"
        raise KeyError(f"no claim with id {id!r}; the claims are: {known}")

    @property
    def claim_ids(self) -> tuple:
        """The ids of the claims, in order."""
        return tuple(c["id"] for c in self.claims)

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


def check_declared(module, result: Result) -> None:
    """Check that ``result`` has exactly the metrics ``module.METRICS`` and the claims
    ``module.CLAIMS`` (ids, in that order), each claim with a source and a criterion.

    Raises ``ValueError`` listing what is missing, extra or out of order.
    """
    name = getattr(module, "__name__", str(module))
    for attr in ("METRICS", "CLAIMS"):
        if not isinstance(getattr(module, attr, None), tuple):
            raise ValueError(f"{name} must declare {attr} as a tuple of str")
    problems = []
    got, want = set(result.metrics), set(module.METRICS)
    if got != want:
        problems.append(f"metrics missing {sorted(want - got)}, undeclared {sorted(got - want)}")
    if len(set(module.METRICS)) != len(module.METRICS):
        problems.append("METRICS has repeated names")
    ids = result.claim_ids
    if ids != tuple(module.CLAIMS):
        problems.append(f"claims {list(ids)} differ from CLAIMS {list(module.CLAIMS)}")
    for c in result.claims:
        missing = [k for k in ("id", "source", "criterion") if not c.get(k)]
        if missing:
            problems.append(f"claim {c['claim']!r} has no {', '.join(missing)}")
    if problems:
        raise ValueError(f"{name}: " + "; ".join(problems))


def get(name: str):
    """Import and return the experiment module ``name``; unknown names raise ``ValueError``."""
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}: expected one of {', '.join(EXPERIMENTS)}")
    return importlib.import_module(f"seqbook.experiments.{name}")


SWEEP_OPTIONS = ("jobs", "scheduler", "cache_dir")


def sweeps(name: str) -> bool:
    """Whether experiment ``name`` sweeps independent runs: its ``run`` takes ``jobs``,
    ``scheduler`` and ``cache_dir`` (see :mod:`seqbook.parallel`)."""
    params = inspect.signature(get(name).run).parameters
    return all(k in params for k in SWEEP_OPTIONS)


def run(
    name: str,
    scale: str | None = None,
    seed: int = 0,
    progress: bool = True,
    *,
    default_jobs: int | None = None,
    **options,
) -> Result:
    """Run experiment ``name`` at ``scale`` (default: ``seqbook.config.scale()``).

    ``options`` go to the experiment's ``run`` (e.g. ``jobs=2, cache_dir=...`` for one that
    sweeps, see ``seqbook.parallel``). For an experiment that sweeps, a sweep option not given
    here is taken from the environment (:func:`seqbook.config.sweep_settings`):
    ``SEQBOOK_JOBS``, ``SEQBOOK_SCHEDULER``, and ``SEQBOOK_CACHE=<folder>``, which caches in
    ``<folder>/<name>`` (what ``python -m seqbook reproduce <name> --cache <folder>/<name>``
    fills). Experiments that do not sweep ignore those variables.

    ``default_jobs`` is the number of workers when neither ``jobs`` nor ``SEQBOOK_JOBS`` says
    (a chapter's choice, e.g. ``2`` for a book-scale sweep, that the reader's environment can
    still override); only for an experiment that sweeps.
    """
    from seqbook import config

    scale = config.check_scale(scale) if scale is not None else config.scale()
    module = get(name)
    if sweeps(name):
        env = config.sweep_settings()
        for key in ("jobs", "scheduler"):
            if key in env:
                options.setdefault(key, env[key])
        if "cache_root" in env:
            options.setdefault("cache_dir", os.path.join(env["cache_root"], name))
        if default_jobs is not None:
            options.setdefault("jobs", default_jobs)
    elif default_jobs is not None:
        raise ValueError(
            f"{name} does not run a sweep (its run() takes no jobs), so default_jobs="
            f"{default_jobs!r} would do nothing; drop it"
        )
    return module.run(scale=scale, seed=seed, progress=progress, **options)
