"""Checks of public arguments: the value as the caller uses it, or an error naming it."""

from __future__ import annotations

import math
import numbers
import os
import re
from collections.abc import Collection, Sequence
from pathlib import Path

import numpy as np


def describe(value) -> str:
    """Type name and a short ``repr`` of ``value`` (cut at 60 characters), for messages."""
    text = repr(value)
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


def _interval(low, high, low_open: bool, high_open: bool) -> str:
    if low is not None and high is not None:
        return f"in {'(' if low_open else '['}{low}, {high}{')' if high_open else ']'}"
    if low is not None:
        return f"{'>' if low_open else '>='} {low}"
    return f"{'<' if high_open else '<='} {high}" if high is not None else ""


def _outside(v, low, high, low_open: bool, high_open: bool) -> bool:
    if low is not None and (v <= low if low_open else v < low):
        return True
    return high is not None and (v >= high if high_open else v > high)


def integer(value, name: str, *, low: int | None = None, high: int | None = None) -> int:
    """An integer in ``[low, high]``; ``bool`` and floats (even ``2.0``) are refused."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {describe(value)}")
    v = int(value)
    if _outside(v, low, high, False, False):
        raise ValueError(f"{name} must be an integer {_interval(low, high, False, False)}, got {v}")
    return v


def real(
    value,
    name: str,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
    unit: str = "",
) -> float:
    """A finite real number within the bounds (strict where ``*_open``), as a ``float``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {describe(value)}")
    try:
        v = float(value)
    except OverflowError:  # an int beyond float range
        v = math.inf if value > 0 else -math.inf
    suffix = f" {unit}" if unit else ""
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}{suffix}")
    if _outside(v, low, high, low_open, high_open):
        allowed = _interval(low, high, low_open, high_open)
        raise ValueError(f"{name} must be {allowed}{suffix}, got {v}{suffix}")
    return v


def boolean(value, name: str) -> bool:
    """``True`` or ``False`` (numpy's ``bool_`` too), nothing else."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {describe(value)}")
    return bool(value)


def choice(value, name: str, options: Collection):
    """One of ``options``; an unhashable value is a :class:`TypeError`."""
    try:
        hash(value)
    except TypeError:
        raise TypeError(f"{name} must be one of {tuple(options)}, got {describe(value)}") from None
    if value not in options:
        raise ValueError(f"{name} must be one of {tuple(options)}, got {value!r}")
    return value


def instance(value, name: str, types, what: str | None = None):
    """``value`` if it is an instance of ``types``; ``what`` names them in the message."""
    if not isinstance(value, types):
        if what is None:
            ts = types if isinstance(types, tuple) else (types,)
            names = (f"{t.__module__}.{t.__qualname__}" for t in ts)
            what = " or ".join(n.removeprefix("builtins.") for n in names)
        raise TypeError(f"{name} must be a {what}, got {describe(value)}")
    return value


def generator(seed, name: str = "seed") -> np.random.Generator:
    """A numpy random generator from ``None``, a non-negative integer or a generator."""
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is None:
        return np.random.default_rng()
    return np.random.default_rng(integer(seed, name, low=0))


def text(value, name: str, *, pattern: str | None = None, what: str | None = None) -> str:
    """A non-empty string, matching the regular expression ``pattern`` if given."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, got {describe(value)}")
    if not value or (pattern is not None and not re.fullmatch(pattern, value)):
        allowed = what or ("a non-empty string" if pattern is None else f"a match of {pattern}")
        raise ValueError(f"{name} must be {allowed}, got {value!r}")
    return value


def path(value, name: str) -> Path:
    """A non-empty file-system path from a ``str`` or ``os.PathLike``."""
    if not isinstance(value, (str, os.PathLike)) or isinstance(value, bytes):
        raise TypeError(f"{name} must be a path (str or os.PathLike), got {describe(value)}")
    if not os.fspath(value):
        raise ValueError(f"{name} must be a non-empty path, got {value!r}")
    return Path(value)


def function(value, name: str, what: str = "a callable"):
    """``value`` if it can be called, else a :class:`TypeError` saying ``what`` it must be."""
    if not callable(value):
        raise TypeError(f"{name} must be {what}, got {describe(value)}")
    return value


def array(
    value,
    name: str,
    *,
    shape: Sequence[int | None] | None = None,
    ndim: int | None = None,
    dtype=float,
    min_size: int = 0,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    unit: str = "",
    nan: bool = False,
) -> np.ndarray:
    """A finite array of ``dtype`` (no truncation; ``nan``: NaN too); ``None`` in ``shape``: any."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as exc:  # ragged nesting
        raise ValueError(f"{name} must be a rectangular array, got {describe(value)}") from exc
    want_int = np.issubdtype(np.dtype(dtype), np.integer)
    kind = raw.dtype.kind
    if want_int and kind == "f" and raw.size == 0:  # [] is float64 to numpy
        kind = "i"
    if raw.dtype == object or kind in "USVMmc" or (want_int and kind not in "iu"):
        need = "integers" if want_int else "real numbers"
        raise TypeError(f"{name} must be an array of {need}, got {describe(value)}")
    if kind == "b":
        raise TypeError(f"{name} must be an array of numbers, not of booleans")
    out = raw.astype(dtype, copy=False)
    if ndim is not None and out.ndim != ndim:
        raise ValueError(f"{name} must have {ndim} dimension(s), got shape {out.shape}")
    if shape is not None:
        shape = tuple(shape)
        if out.ndim != len(shape) or any(s not in (None, d) for s, d in zip(shape, out.shape)):
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape)
            want += ",)" if len(shape) == 1 else ")"
            raise ValueError(f"{name} must have shape {want}, got shape {out.shape}")
    if out.size < min_size:
        raise ValueError(f"{name} must have at least {min_size} element(s), got {out.size}")
    if not want_int and out.size and not np.all(np.isfinite(out) | (nan & np.isnan(out))):
        bad = int(np.sum(~np.isfinite(out))) - (int(np.sum(np.isnan(out))) if nan else 0)
        suffix = f" (in {unit})" if unit else ""
        raise ValueError(f"{name} must be finite{suffix}; it has {bad} NaN or infinite entries")
    if out.size and (low is not None or high is not None):
        lo, hi = out.min(), out.max()
        if _outside(lo, low, high, low_open, False) or _outside(hi, low, high, low_open, False):
            suffix = f" {unit}" if unit else ""
            raise ValueError(
                f"{name} must have entries {_interval(low, high, low_open, False)}{suffix}, "
                f"got entries in [{lo}, {hi}]{suffix}"
            )
    return out


def indices(value, name: str, *, size: int, min_size: int = 0, ndim: int | None = None):
    """Integer grid indices in ``[0, size)`` as int64; floats are refused, not truncated."""
    k = array(value, name, dtype=np.int64, ndim=ndim, min_size=min_size)
    if k.size and (k.min() < 0 or k.max() >= size):
        raise ValueError(
            f"{name} must hold indices in [0, {size - 1}], got values in [{k.min()}, {k.max()}]"
        )
    return k


def finite_result(values, what: str) -> np.ndarray:
    """Refuse complex, NaN or infinite values that ``what`` computed."""
    raw = np.asarray(values)
    if raw.dtype.kind == "c":
        raise ValueError(f"{what} returned complex values; a cost must be real")
    if raw.dtype.kind not in "biuf":
        raise TypeError(f"{what} returned {raw.dtype} values, not real numbers")
    v = raw.astype(float)
    if v.size and not np.all(np.isfinite(v)):
        bad = int(np.sum(~np.isfinite(v)))
        raise ValueError(f"{what} returned {bad} NaN or infinite value(s) of {v.size}")
    return v


def frozen(values, dtype=float) -> np.ndarray:
    """A read-only copy of ``values`` as ``dtype`` (``None``: keep theirs), for result fields."""
    a = np.array(values, dtype=dtype)
    a.flags.writeable = False
    return a
