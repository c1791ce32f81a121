"""Checkpoints: ``.npz`` files with a JSON header, never pickle.

A checkpoint holds named float/int/bool arrays (a model's ``params``) and a JSON header under the
reserved name ``__header__`` (a uint8 array of UTF-8 bytes)::

    {"format": "seqbook-checkpoint", "format_version": 1, "library_version": "0.1.0",
     "model_class": "CTRNN", "seed": 0, "arrays": {"W": {"shape": [20, 20], "dtype": "float64"}},
     "meta": {...}}

``load`` reads with ``allow_pickle=False`` and checks the header against the arrays, so a
truncated, foreign or tampered file is refused with a ``ValueError`` that says what is wrong.
``save`` writes to a temporary file in the same folder and renames it, so a failed save leaves
no file (and never a half-written one) behind.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

FORMAT = "seqbook-checkpoint"
FORMAT_VERSION = 1
HEADER_KEY = "__header__"
_ALLOWED_KINDS = "biuf"  # bool, signed/unsigned int, float


def _check_params(params: dict) -> dict[str, np.ndarray]:
    if not isinstance(params, dict):
        raise TypeError(f"params must be a dict of arrays, got {type(params).__name__}")
    out = {}
    for name, value in params.items():
        if not isinstance(name, str) or not name or name == HEADER_KEY or "/" in name:
            raise ValueError(
                f"array names must be non-empty strings without '/' and not {HEADER_KEY!r}, "
                f"got {name!r}"
            )
        arr = np.asarray(value)
        if arr.dtype.kind not in _ALLOWED_KINDS:
            raise ValueError(
                f"params[{name!r}] has dtype {arr.dtype} ({type(value).__name__}); checkpoints hold "
                f"only bool, integer and float arrays (no objects, strings or pickles)"
            )
        out[name] = arr
    return out


def save(path: str | os.PathLike, params: dict, meta: dict | None = None) -> Path:
    """Save ``params`` (arrays) and ``meta`` (JSON-serialisable) to ``path`` (``.npz``).

    Parameters
    ----------
    path : str or Path
        Destination; ``.npz`` is appended if missing.
    params : dict[str, ndarray]
        Named numeric arrays.
    meta : dict, optional
        JSON-serialisable metadata. The keys ``"model_class"`` and ``"seed"`` are copied to the
        top of the header.

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    if path.suffix != ".npz":
        path = path.with_name(path.name + ".npz")
    arrays = _check_params(params)
    meta = dict(meta or {})
    from seqbook import __version__

    header = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "library_version": __version__,
        "model_class": meta.get("model_class"),
        "seed": meta.get("seed"),
        "arrays": {k: {"shape": list(a.shape), "dtype": str(a.dtype)} for k, a in arrays.items()},
        "meta": meta,
    }
    try:
        text = json.dumps(header, allow_nan=False)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"meta must be JSON-serialisable (finite numbers only): {exc}") from None
    blob = np.frombuffer(text.encode("utf-8"), dtype=np.uint8)
    if not path.parent.exists():
        raise ValueError(f"cannot save {path}: the folder {path.parent} does not exist")
    return _replace_atomically(
        path, ".seqbook-", ".npz.tmp", "wb", lambda fh: np.savez(fh, **{HEADER_KEY: blob}, **arrays)
    )


def _replace_atomically(path: Path, prefix: str, suffix: str, mode: str, write) -> Path:
    """Write ``path`` through ``write(file)`` into a temporary file of the same folder, then
    rename it over ``path``: a reader (or a run stopped midway) sees the old file or the new
    one, never half of one, and a failed write leaves the old file and no temporary behind."""
    fd, tmp = tempfile.mkstemp(prefix=prefix, suffix=suffix, dir=path.parent)
    try:
        with os.fdopen(fd, mode) as fh:
            write(fh)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def load_json_table(path: str | os.PathLike, what: str = "table") -> dict:
    """A JSON object of rows, ``{key: {...}}``, kept in ``path``; ``{}`` if the file does not exist.

    A file that holds anything else (a list, or a value that is not an object) is refused with a
    ``ValueError`` naming ``what`` was expected, never silently replaced by an empty table. The
    benchmark reports (``benchmarks/chapter_times.json``, ``benchmarks/paper_times.json``) are kept
    this way, so that runs in several sittings add their rows to one file.
    """
    path = Path(path)
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path} is not valid JSON ({exc}); expected a {what}") from None
    if not isinstance(data, dict) or not all(isinstance(v, dict) for v in data.values()):
        raise ValueError(
            f"{path} is not a {what}: expected a JSON object of rows ({{key: {{...}}}}), "
            f"got {type(data).__name__}"
        )
    return data


def save_json_table(path: str | os.PathLike, data: dict) -> Path:
    """Write ``data`` (a JSON-serialisable object, finite numbers only) to ``path`` atomically
    (as :func:`save`: a temporary file in the same folder, then renamed). Keys are sorted, one
    per line."""
    path = Path(path)
    if not isinstance(data, dict):
        raise TypeError(f"data must be a dict of rows, got {type(data).__name__}")
    text = json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n"
    return _replace_atomically(path, f".{path.name}-", ".tmp", "w", lambda fh: fh.write(text))


def read_header(path: str | os.PathLike) -> dict:
    """The JSON header of checkpoint ``path`` (validated), without loading the arrays."""
    with _open(path) as npz:
        return _header(npz, path)


def _open(path):
    path = Path(path)
    if not path.exists():
        raise ValueError(f"no checkpoint at {path}")
    try:
        return np.load(path, allow_pickle=False)
    except (zipfile.BadZipFile, OSError, EOFError) as exc:
        raise ValueError(
            f"{path} is not a readable .npz checkpoint (truncated or not an npz file: {exc})"
        ) from None


def _header(npz, path) -> dict:
    if HEADER_KEY not in npz.files:
        raise ValueError(
            f"{path} is a plain .npz without a seqbook header ({HEADER_KEY!r} missing); "
            f"save checkpoints with seqbook.io.save"
        )
    try:
        raw = npz[HEADER_KEY]
        header = json.loads(raw.tobytes().decode("utf-8"))
    except (ValueError, UnicodeDecodeError, zipfile.BadZipFile, OSError, EOFError) as exc:
        raise ValueError(f"{path}: the checkpoint header is unreadable ({exc})") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise ValueError(f"{path}: not a seqbook checkpoint (format {header.get('format')!r})")
    version = header.get("format_version")
    if version != FORMAT_VERSION:
        raise ValueError(
            f"{path}: checkpoint format version {version!r}, this library reads version "
            f"{FORMAT_VERSION}"
        )
    return header


def load(path: str | os.PathLike) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Load a checkpoint written by :func:`save`.

    Returns
    -------
    params : dict[str, ndarray]
    meta : dict
        The ``meta`` given to :func:`save`, plus ``"library_version"`` and ``"format_version"``
        of the file.

    Raises
    ------
    ValueError
        Missing, truncated or foreign file; wrong format version; arrays that disagree with the
        header; an object (pickled) array.
    """
    with _open(path) as npz:
        header = _header(npz, path)
        expected = header.get("arrays", {})
        names = [f for f in npz.files if f != HEADER_KEY]
        if sorted(names) != sorted(expected):
            raise ValueError(
                f"{path}: arrays {sorted(names)} do not match the header's {sorted(expected)}"
            )
        params = {}
        for name in names:
            try:
                arr = npz[name]
            except ValueError as exc:  # object arrays need pickle, which is refused
                raise ValueError(
                    f"{path}: array {name!r} cannot be read without pickle ({exc}); "
                    f"checkpoints never hold object arrays"
                ) from None
            except (zipfile.BadZipFile, OSError, EOFError) as exc:
                raise ValueError(
                    f"{path}: array {name!r} is truncated or corrupt ({exc})"
                ) from None
            spec = expected[name]
            if list(arr.shape) != spec["shape"] or str(arr.dtype) != spec["dtype"]:
                raise ValueError(
                    f"{path}: array {name!r} has shape {arr.shape} dtype {arr.dtype}, the header "
                    f"says shape {tuple(spec['shape'])} dtype {spec['dtype']}"
                )
            params[name] = arr
    meta = dict(header.get("meta", {}))
    meta["library_version"] = header.get("library_version")
    meta["format_version"] = header.get("format_version")
    return params, meta


class Checkpointable:
    """Mixin: ``save(path)`` / ``load(path)`` for any object that can be written as arrays + JSON.

    A class provides two methods and gets ``save``/``load`` (through :func:`save` and :func:`load`:
    npz + JSON header, never pickle)::

        def to_checkpoint(self) -> tuple[dict[str, ndarray], dict]:   # (arrays, meta)
        @classmethod
        def from_checkpoint(cls, arrays, meta): ...                     # the inverse

    ``meta`` gets ``"model_class": type(self).__name__`` unless it names one itself, and
    :meth:`load` refuses a checkpoint of another class with a ``ValueError`` naming both (use
    :meth:`check_checkpoint_class` in ``from_checkpoint`` for the same check).

    Examples
    --------
    >>> import numpy as np, tempfile, os
    >>> class Counter(Checkpointable):
    ...     def __init__(self, n):
    ...         self.n = np.asarray(n)
    ...     def to_checkpoint(self):
    ...         return {"n": self.n}, {}
    ...     @classmethod
    ...     def from_checkpoint(cls, arrays, meta):
    ...         cls.check_checkpoint_class(meta)
    ...         return cls(arrays["n"])
    >>> path = Counter([1, 2]).save(os.path.join(tempfile.mkdtemp(), "c"))
    >>> Counter.load(path).n
    array([1, 2])
    """

    def to_checkpoint(self) -> tuple[dict[str, np.ndarray], dict]:  # pragma: no cover - abstract
        raise NotImplementedError(f"{type(self).__name__} must define to_checkpoint()")

    @classmethod
    def from_checkpoint(cls, arrays: dict[str, np.ndarray], meta: dict):  # pragma: no cover
        raise NotImplementedError(f"{cls.__name__} must define from_checkpoint(arrays, meta)")

    @classmethod
    def check_checkpoint_class(cls, meta: dict) -> None:
        """``ValueError`` unless ``meta["model_class"]`` is this class's name."""
        if meta.get("model_class") != cls.__name__:
            raise ValueError(
                f"checkpoint holds model_class {meta.get('model_class')!r}, expected {cls.__name__!r}"
            )

    def save(self, path: str | os.PathLike) -> Path:
        """Save to ``path`` (``.npz`` appended if missing) with :func:`save`; returns the path."""
        arrays, meta = self.to_checkpoint()
        meta = dict(meta)
        meta.setdefault("model_class", type(self).__name__)
        return save(path, arrays, meta)

    @classmethod
    def load(cls, path: str | os.PathLike):
        """Load an object saved with :meth:`save` (``ValueError`` for a foreign checkpoint)."""
        arrays, meta = load(path)
        return cls.from_checkpoint(arrays, meta)
