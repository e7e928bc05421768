"""Continuous parameters on qubit registers: an :class:`Axis` per parameter, a :class:`Grid`.

A bounded axis follows Eq. (2), both bounds on the grid; a periodic one has the step
``(high - low) / 2**n``. Axis 0 takes the low qubits; bitstrings in Qiskit's order.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from .budget import require_memory
from .validation import array, boolean, choice, indices, instance, integer, real, text

__all__ = ["Axis", "Grid"]

MAX_CHUNK = 1 << 30  # configurations per chunk of a sweep
_SNAP = 1e-9  # a value this fraction of a step below a level is that level (exact round trip)


@dataclass(frozen=True)
class Axis:
    """One parameter on ``qubits`` qubits, in ``[low, high]`` (``unit``); ``periodic`` wraps.

    Examples
    --------
    >>> axis = Axis("l", 0.1, 2.0, 9, unit="m")
    >>> axis.levels, round(axis.resolution, 5), int(axis.index(1.0))
    (512, 0.00372, 242)
    """

    name: str
    low: float
    high: float
    qubits: int
    periodic: bool = False
    unit: str = ""

    def __post_init__(self) -> None:
        name = text(self.name, "Axis name")
        where = f"Axis {name!r}"
        low, high = real(self.low, f"{where}: low"), real(self.high, f"{where}: high")
        if not low < high:
            raise ValueError(f"{where}: low must be < high, got low={low}, high={high}")
        qubits = integer(self.qubits, f"{where}: qubits", low=1, high=30)
        periodic = boolean(self.periodic, f"{where}: periodic")
        if not isinstance(self.unit, str) or self.unit:
            text(self.unit, f"{where}: unit")  # "" is no unit
        span = high - low
        step = span / ((1 << qubits) - (0 if periodic else 1))
        if not (math.isfinite(span) and step > 0):
            raise ValueError(
                f"{where}: the span high - low = {span} must be a finite positive number "
                f"whose step over {1 << qubits} levels is > 0; got low={low}, high={high}"
            )
        fields = {"low": low, "high": high, "qubits": qubits, "periodic": periodic}
        for field_name, value in fields.items():
            object.__setattr__(self, field_name, value)

    @property
    def levels(self) -> int:
        """Number of grid levels, ``2**qubits``."""
        return 1 << self.qubits

    @property
    def resolution(self) -> float:
        """Spacing between neighbouring levels, in the axis unit."""
        return (self.high - self.low) / (self.levels - (0 if self.periodic else 1))

    @property
    def values(self) -> np.ndarray:
        """All levels, shape ``(2**qubits,)``, ascending."""
        return self._level_values(np.arange(self.levels, dtype=float))

    def _level_values(self, k: np.ndarray) -> np.ndarray:
        z = self.low + self.resolution * k  # clipped below: the top level is ``high`` exactly
        return z if self.periodic else np.minimum(z, self.high)

    def value(self, index: np.ndarray | int) -> np.ndarray:
        """Level ``index`` (any shape) -> parameter value."""
        return self._level_values(indices(index, f"Axis {self.name!r}: index", size=self.levels))

    def index(self, value: np.ndarray | float, *, rounding: str = "floor") -> np.ndarray:
        """Value -> level (int64; ``"floor"``: Eq. (2), ``"nearest"``); periodic axes wrap."""
        z = array(value, f"Axis {self.name!r}: value", unit=self.unit)
        return self._index(z, choice(rounding, "rounding", ("floor", "nearest")))

    def _index(self, z: np.ndarray, rounding: str) -> np.ndarray:
        if self.periodic:
            z = self.low + np.mod(z - self.low, self.high - self.low)
        elif z.size and (z.min() < self.low or z.max() > self.high):
            raise ValueError(
                f"Axis {self.name!r}: value must be in [{self.low}, {self.high}], "
                f"got values in [{z.min()}, {z.max()}]"
            )
        x = (z - self.low) / self.resolution
        k = (np.floor(x + _SNAP) if rounding == "floor" else np.rint(x)).astype(np.int64)
        return np.mod(k, self.levels) if self.periodic else np.clip(k, 0, self.levels - 1)


class Grid:
    """Cartesian product of axes: flat index ``(...)`` <-> values ``(..., num_axes)``.

    Examples
    --------
    >>> length = Axis("l", 0.0, 1.0, 2, unit="m")
    >>> grid = Grid([length, Axis("theta", 0.0, 2 * np.pi, 1, periodic=True)])
    >>> grid.size, grid.names
    (8, ('l', 'theta'))
    >>> int(grid.encode(grid.decode(5))), grid.bitstring(5)
    (5, '101')
    """

    def __init__(self, axes: Sequence[Axis]):
        if isinstance(axes, (Axis, str)) or not isinstance(axes, Iterable):
            raise TypeError(f"axes must be a sequence of Axis, got {type(axes).__name__}")
        axes = tuple(axes)
        if not axes:
            raise ValueError("axes must hold at least one Axis, got none")
        for i, a in enumerate(axes):
            instance(a, f"axes[{i}]", Axis, "qkinlib.encoding.Axis")
        names = [a.name for a in axes]
        if len(set(names)) != len(names):
            raise ValueError(f"axes must have unique names, got {names}")
        if sum(a.qubits for a in axes) > 62:
            raise ValueError("Grid must have at most 62 qubits in total (indices are int64)")
        self.axes = axes
        self.offsets = tuple(int(x) for x in np.cumsum([0] + [a.qubits for a in axes[:-1]]))

    def __repr__(self) -> str:
        inner = ", ".join(f"{a.name}:{a.qubits}q" for a in self.axes)
        return f"Grid({inner}; {self.num_qubits} qubits)"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Grid) and self.axes == other.axes

    def __hash__(self) -> int:
        return hash(self.axes)

    @property
    def names(self) -> tuple[str, ...]:
        """Axis names in grid order."""
        return tuple(a.name for a in self.axes)

    @property
    def num_qubits(self) -> int:
        """Total qubits N = sum of the axes' qubits."""
        return sum(a.qubits for a in self.axes)

    @property
    def size(self) -> int:
        """Number of configurations M = 2**N (a Python int)."""
        return 1 << self.num_qubits

    def axis(self, name: str) -> Axis:
        """The axis called ``name``."""
        text(name, "name")
        for a in self.axes:
            if a.name == name:
                return a
        raise ValueError(f"name: the grid has no axis {name!r}; its axes are {list(self.names)}")

    def column(self, name: str) -> int:
        """Position of axis ``name`` in the last dimension of :meth:`decode`'s output."""
        self.axis(name)
        return self.names.index(name)

    def qubit_indices(self, name: str) -> range:
        """The qubits (Qiskit indices) that hold axis ``name``, least significant first."""
        i = self.column(name)
        return range(self.offsets[i], self.offsets[i] + self.axes[i].qubits)

    def split(self, index: np.ndarray | int) -> np.ndarray:
        """Flat index -> per-axis level indices, shape ``(..., num_axes)``, int64."""
        k = indices(index, "index", size=self.size)
        return np.stack([(k >> o) & (a.levels - 1) for a, o in zip(self.axes, self.offsets)], -1)

    def join(self, levels: np.ndarray) -> np.ndarray:
        """Per-axis level indices ``(..., num_axes)`` -> flat index ``(...)``."""
        lv = array(levels, "levels", dtype=np.int64)
        if lv.shape[-1:] != (len(self.axes),):
            raise ValueError(f"levels must have shape (..., {len(self.axes)}), got {lv.shape}")
        k = np.zeros(lv.shape[:-1], dtype=np.int64)
        for i, (a, off) in enumerate(zip(self.axes, self.offsets)):
            k |= indices(lv[..., i], f"levels of axis {a.name!r}", size=a.levels) << off
        return k

    def decode(self, index: np.ndarray | int) -> np.ndarray:
        """Flat index (any shape) -> parameter values, shape ``(..., num_axes)``."""
        lv = self.split(index)
        return np.stack([a._level_values(lv[..., i]) for i, a in enumerate(self.axes)], axis=-1)

    def encode(self, values: np.ndarray, *, rounding: str = "floor") -> np.ndarray:
        """Parameter values ``(..., num_axes)`` -> flat index ``(...)`` (Eq. (2))."""
        z = self._configurations(values)
        choice(rounding, "rounding", ("floor", "nearest"))
        k = np.zeros(z.shape[:-1], dtype=np.int64)
        for i, (a, off) in enumerate(zip(self.axes, self.offsets)):
            k |= a._index(z[..., i], rounding) << off
        return k

    def _configurations(self, values) -> np.ndarray:
        z = array(values, "values")
        if z.shape[-1:] != (len(self.axes),):
            n, names = len(self.axes), list(self.names)
            raise ValueError(f"values must have shape (..., {n}) (axes {names}), got {z.shape}")
        return z

    def bitstring(self, index: int) -> str:
        """Flat index -> measured bitstring in Qiskit order (qubit N-1 first, qubit 0 last)."""
        k = integer(index, "index", low=0, high=self.size - 1)
        return format(k, f"0{self.num_qubits}b")

    def from_bitstring(self, bits: str) -> int:
        """Inverse of :meth:`bitstring`; spaces (Qiskit register separators) are ignored."""
        s = text(bits, "bits").replace(" ", "")
        if len(s) != self.num_qubits or set(s) - {"0", "1"}:
            raise ValueError(f"bits must be a bitstring of {self.num_qubits} 0/1s, got {bits!r}")
        return int(s, 2)

    def chunks(self, chunk_size: int = 1 << 22) -> Iterator[range]:
        """Consecutive index ranges covering the grid, each at most ``chunk_size`` long."""
        chunk_size = integer(chunk_size, "chunk_size", low=1, high=MAX_CHUNK)
        size = self.size
        return (range(s, min(s + chunk_size, size)) for s in range(0, size, chunk_size))

    def all_values(self) -> np.ndarray:
        """Every configuration, shape ``(2**N, num_axes)``."""
        require_memory(3 * self.size * len(self.axes) * 8, f"all values of {self!r}")
        return self.decode(np.arange(self.size, dtype=np.int64))  # levels, values, stack
