"""Results on disk (``np.savez``, never unpickled), keyed by ``kind``, ``params``, library.

In ``$QKINLIB_CACHE_DIR``, else ``_build/qkinlib-cache`` beside an editable install, else
``~/.cache/qkinlib``.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from collections.abc import Callable, Mapping
from functools import cache
from pathlib import Path

import numpy as np

from . import __version__
from .validation import function, instance
from .validation import path as _path

__all__ = ["cached"]

_PACKAGE = Path(__file__).resolve().parent
_META = "__key__"  # the entry's key material, stored beside the arrays


def _file_hash(root: Path) -> str:
    h = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        if "__pycache__" in path.parts or path.suffix in (".pyc", ".pyo"):
            continue
        h.update(str(path.relative_to(root)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


@cache
def _fingerprint_of(root: str) -> str:
    parts = [f"qkinlib {__version__}", _file_hash(Path(root)), sys.version, np.__version__]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def library_fingerprint(root: str | os.PathLike | None = None) -> str:
    """SHA-256 (hex) of the package at ``root`` (default: the one in use), once per process."""
    return _fingerprint_of(str(Path(root or _PACKAGE).resolve()))


def case_params(case) -> dict:
    """A case's description for a key."""
    return {
        "name": case.name,
        "grid": repr(case.grid),
        "axes": [[a.name, a.low, a.high, a.qubits, a.periodic] for a in case.grid.axes],
        "targets": np.asarray(case.targets, dtype=float).tolist(),
        "tolerance": float(case.tolerance),
        "terms": [[t.name, float(t.weight)] for t in case.cost.terms],
        "arms": [repr(arm) for arm in case.arms],
    }


def _plain(value):  # a seed of np.int64(7) is 7
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"{type(value).__name__} is not a number, string, list or dict")


def _material(kind: str, params: Mapping, fingerprint: str) -> str:
    if not isinstance(kind, str) or not kind:
        raise ValueError(f"kind must be a non-empty string, got {kind!r}")
    try:
        text = json.dumps(dict(params), sort_keys=True, allow_nan=False, default=_plain)
    except (TypeError, ValueError) as err:
        raise ValueError(
            f"params must be JSON-serialisable (numbers, strings, ...): {err}"
        ) from None
    return json.dumps({"kind": kind, "params": json.loads(text), "library": fingerprint})


def cache_key(kind: str, params: Mapping, *, fingerprint: str | None = None) -> str:
    """The SHA-256 (hex) naming the entry of ``kind`` with ``params`` for this library."""
    material = _material(kind, params, fingerprint or library_fingerprint())
    return hashlib.sha256(material.encode()).hexdigest()


def cache_dir() -> Path:
    """Where entries live."""
    if os.environ.get("QKINLIB_CACHE_DIR"):
        return Path(os.environ["QKINLIB_CACHE_DIR"])
    if (_PACKAGE.parent / "pyproject.toml").is_file():
        return _PACKAGE.parent / "_build" / "qkinlib-cache"
    return Path.home() / ".cache" / "qkinlib"


def cached(
    kind: str,
    params: Mapping,
    compute: Callable[[], Mapping],
    *,
    directory: str | os.PathLike | None = None,
) -> dict:
    """``compute()``'s mapping of names to arrays, from disk if computed for ``params`` before.

    Examples
    --------
    >>> with tempfile.TemporaryDirectory() as d:
    ...     first = cached("total", {"n": 3}, lambda: {"sum": 6}, directory=d)
    >>> int(first["sum"])
    6
    """
    instance(params, "params", Mapping)
    function(compute, "compute", "a callable () -> mapping of arrays")
    if directory not in (None, ""):
        _path(directory, "directory")
    material = _material(kind, params, library_fingerprint())
    path = Path(directory or cache_dir()) / f"{kind}-{cache_key(kind, params)[:32]}.npz"
    try:
        with np.load(path, allow_pickle=False) as data:
            if str(data[_META]) == material:
                return {k: data[k] for k in data.files if k != _META}
    except (OSError, ValueError, KeyError, EOFError):  # missing, damaged or foreign: recompute
        pass
    value = compute()
    if not isinstance(value, Mapping) or _META in value:
        raise ValueError(f"compute must return a mapping of arrays without {_META!r}")
    arrays = {str(k): np.asarray(v) for k, v in value.items()}
    if any(a.dtype == object for a in arrays.values()):
        raise ValueError("compute must return numeric or string arrays (no Python objects)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".npz.tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **{_META: np.array(material)}, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return arrays
