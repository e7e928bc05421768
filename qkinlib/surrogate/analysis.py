"""A trained surrogate against the analytic model: whole-grid sweeps, errors, oracles, spectra.

Fourier view (Schuld, Sweke & Meyer 2021): ``K_i`` uploads of ``phi_i`` give ``|omega_i| <= K_i``.
"""

from __future__ import annotations

from concurrent.futures import Executor
from dataclasses import dataclass
from functools import partial
from itertools import product

import numpy as np

from .. import budget
from ..budget import require_memory
from ..cases import Case
from ..kinematics import planar_fk
from ..sweep import check_executor, imap_blocks
from ..validation import indices as check_indices
from ..validation import instance, integer, real
from .model import SurrogateModel, SurrogateParams, _check_case

CHUNK = 1 << 16  # grid points per batch of the sweeps


@dataclass(frozen=True)
class Accuracy:
    """Position error at ``points`` configurations, all arms pooled: RMSE, max and mean (m)."""

    points: int
    rmse: float
    max_error: float
    mean_error: float


@dataclass(frozen=True)
class OracleConfusion:
    """The surrogate's oracle ``cost <= epsilon`` (m^2) against the analytic one: 4 counts."""

    epsilon: float
    both: int
    surrogate_only: int
    analytic_only: int
    neither: int

    @property
    def size(self) -> int:
        """Grid points compared."""
        return self.both + self.surrogate_only + self.analytic_only + self.neither

    @property
    def agreement(self) -> float:
        """Fraction of grid points on which the two oracles agree."""
        return (self.both + self.neither) / self.size

    @property
    def analytic_marked(self) -> int:
        """Grid points the analytic oracle marks."""
        return self.both + self.analytic_only

    @property
    def recall(self) -> float:
        """Fraction of analytic solutions the surrogate marks (nan if none)."""
        return self.both / self.analytic_marked if self.analytic_marked else float("nan")

    @property
    def precision(self) -> float:
        """Fraction of the surrogate's marks that are solutions (nan if it marks none)."""
        marked = self.both + self.surrogate_only
        return self.both / marked if marked else float("nan")


def _check(case, model, params) -> None:  # model: a SurrogateModel or has its sweep interface
    instance(case, "case", Case, "qkinlib.cases.Case")
    for method in ("check_grid", "check_params", "encode", "positions_from_encoded"):
        if not callable(getattr(model, method, None)):
            what = f"a qkinlib.surrogate.SurrogateModel (or have its {method})"
            raise TypeError(f"model must be {what}, got {type(model).__name__}")
    _check_case(model, case)
    model.check_params(params)


def _predict(case, model, params, start: int, stop: int):
    values = case.grid.decode(np.arange(start, stop, dtype=np.int64))
    trusted = isinstance(model, SurrogateModel)
    phi = model._encode(case.grid, values) if trusted else model.encode(case.grid, values)
    return values, model.positions_from_encoded(params, phi)


def _require_sweep(case, model, params) -> None:
    if case.grid.size <= 1 << 22:
        return
    rate = budget.measured_rate(lambda: _predict(case, model, params, 0, 4096), 4096)
    what = f"evaluating the surrogate on all 2**{case.grid.num_qubits} grid points"
    hint = "use fewer qubits per parameter or evaluate held-out points with accuracy()"
    budget.require_time(case.grid.size / rate, what, hint=hint)


def _sweep(case, model, params, chunk_size, cost: bool) -> np.ndarray:
    chunk_size = integer(chunk_size, "chunk_size", low=1, high=1 << 26)
    _check(case, model, params)
    shape = (case.grid.size,) if cost else (case.grid.size, len(case.arms), 2)
    require_memory(8 * int(np.prod(shape)), f"the surrogate's predictions over {case.grid!r}")
    _require_sweep(case, model, params)
    out = np.empty(shape)
    for block in case.grid.chunks(chunk_size):
        p = _predict(case, model, params, block.start, block.stop)[1]
        out[block.start : block.stop] = case.cost_from_positions(p) if cost else p
    return out


def predict_grid(
    case: Case, model: SurrogateModel, params: SurrogateParams, *, chunk_size: int = CHUNK
) -> np.ndarray:
    """The surrogate's end effector for every grid configuration, ``(2**N, arms, 2)`` m.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.two_dof(2)
    >>> p = predict_grid(case, *surrogate.load_pretrained(case), chunk_size=100)
    >>> p.shape, bool(np.abs(p - case.end_effectors(case.grid.all_values())).max() < 1e-5)
    ((256, 1, 2), True)
    """
    return _sweep(case, model, params, chunk_size, cost=False)


def surrogate_cost(
    case: Case, model: SurrogateModel, params: SurrogateParams, *, chunk_size: int = CHUNK
) -> np.ndarray:
    """The cost Hamiltonian diagonal (m^2, ``(2**N,)``) with the surrogate in place of FK.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.one_dof(2)
    >>> cost = surrogate_cost(case, *surrogate.load_pretrained(case))
    >>> bool(np.abs(cost - case.position_cost(case.grid.all_values())).max() < 1e-6)
    True
    """
    return _sweep(case, model, params, chunk_size, cost=True)


def accuracy(case: Case, model: SurrogateModel, params: SurrogateParams, indices) -> Accuracy:
    """Position error against analytic FK at grid ``indices`` ``(n,)``, ``n >= 1`` (m).

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.two_dof(3)
    >>> acc = accuracy(case, *surrogate.load_pretrained(case), np.arange(0, case.grid.size, 8))
    >>> acc.points, acc.rmse < 1e-5, acc.max_error < 1e-5
    (512, True, True)
    """
    _check(case, model, params)
    idx = check_indices(indices, "indices", size=case.grid.size, ndim=1, min_size=1)
    values = case.grid.decode(idx)
    phi = model._encode(case.grid, values) if isinstance(model, SurrogateModel) else idx
    p = model.positions_from_encoded(params, phi)
    err = np.linalg.norm(p - case.end_effectors(values), axis=-1)
    return Accuracy(idx.size, float(np.sqrt(np.mean(err**2))), float(err.max()), float(err.mean()))


def _confusion(case, model, params, eps, start: int, stop: int) -> np.ndarray:  # of one block
    values, predicted = _predict(case, model, params, start, stop)
    s, a = case.cost_from_positions(predicted) <= eps, case.position_cost(values) <= eps
    return np.array([np.sum(s & a), np.sum(s & ~a), np.sum(~s & a), np.sum(~s & ~a)], np.int64)


def oracle_confusion(
    case: Case,
    model: SurrogateModel,
    params: SurrogateParams,
    *,
    epsilon: float | None = None,
    chunk_size: int = CHUNK,
    executor: Executor | None = None,
) -> OracleConfusion:
    """The surrogate's and the analytic oracle ``cost <= epsilon`` (m^2) on every grid point.

    ``epsilon`` defaults to ``case.epsilon``; blocks run on ``executor`` (``None``: here).

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.two_dof(3)
    >>> c = oracle_confusion(case, *surrogate.load_pretrained(case), epsilon=0.01)
    >>> c.size, c.both, c.surrogate_only, c.analytic_only, c.agreement
    (4096, 10, 0, 0, 1.0)
    """
    _check(case, model, params)
    eps = case.epsilon if epsilon is None else real(epsilon, "epsilon", low=0.0, unit="m^2")
    chunk_size = integer(chunk_size, "chunk_size", low=1, high=1 << 26)
    executor = check_executor(executor)
    _require_sweep(case, model, params)
    counts = np.zeros(4, dtype=np.int64)
    block = partial(_confusion, case, model, params, float(eps))
    for part in imap_blocks(block, case.grid.size, block_size=chunk_size, executor=executor):
        counts += part
    return OracleConfusion(float(eps), *(int(c) for c in counts))


@dataclass(frozen=True, eq=False)
class SpectrumComparison:
    """One arm's exact Fourier coefficients ``(F, 2)`` (m) of the model and of FK.

    ``p(phi) = Re sum_j c[j] exp(i frequencies[j] . phi)``; the distance is RMS over the
    torus, ``leakage`` its part outside the FK support (coefficients above 1e-9 m).
    """

    frequencies: np.ndarray
    model_coefficients: np.ndarray
    fk_coefficients: np.ndarray
    coefficient_distance: float
    leakage: float
    fk_support: int
    model_support: int


@dataclass(frozen=True, eq=False)
class FourierAnalysis:
    """Least-squares floor (m) of the model's spectrum; per arm spectra (linear lengths: None)."""

    features: tuple[int, ...]
    train_rmse: float
    test_rmse: float
    spectra: tuple[SpectrumComparison, ...] | None


def _inputs(model: SurrogateModel, arm: int) -> list[int]:
    return sorted({i for ups in model.arms[arm].uploads for i in ups})


def _degrees(model: SurrogateModel, arm: int) -> tuple[int, ...]:
    """``K_i``: the ``RY`` uploads of each input the arm reads (ascending input order)."""
    return tuple(sum(u.count(i) for u in model.arms[arm].uploads) for i in _inputs(model, arm))


def _series(function, model: SurrogateModel, arm: int):
    """Frequencies and exact coefficients of ``function(phi) -> (n, 2)`` (FFT, ``2 K + 1``)."""
    inputs, sizes = _inputs(model, arm), [2 * k + 1 for k in _degrees(model, arm)]
    axes = [2 * np.pi * np.arange(s) / s for s in sizes]
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(inputs))
    phi = np.zeros((mesh.shape[0], len(model.inputs)))
    phi[:, inputs] = mesh
    coeff = np.fft.fftn(function(phi).reshape(*sizes, 2), axes=tuple(range(len(sizes))))
    freqs = product(*[np.fft.fftfreq(s, 1.0 / s).round().astype(int) for s in sizes])
    return np.array(list(freqs)).reshape(-1, len(sizes)), coeff.reshape(-1, 2) / mesh.shape[0]


def _fk(model: SurrogateModel, arm: int, phi) -> np.ndarray:  # analytic, (n, 2) m
    planar, names, z = model.arms[arm].arm, model.input_names, model.decode_inputs(phi)
    q = np.stack([z[:, names.index(a)] for a in planar.angles], axis=1)
    lengths = [
        z[:, names.index(x)] if isinstance(x, str) else np.full_like(z[:, 0], x)
        for x in planar.lengths
    ]
    return planar_fk(q, np.stack(lengths, axis=1), base=planar.base)


def _spectrum(model: SurrogateModel, params: SurrogateParams, arm: int) -> SpectrumComparison:
    freqs, c_model = _series(lambda p: model.positions_from_encoded(params, p)[:, arm], model, arm)
    _, c_fk = _series(lambda phi: _fk(model, arm, phi), model, arm)
    outside = np.max(np.abs(c_fk), axis=1) <= 1e-9
    distance = float(np.sqrt(np.sum(np.abs(c_model - c_fk) ** 2)))
    leakage = float(np.sqrt(np.sum(np.abs(c_model[outside]) ** 2)))
    supports = int(np.sum(~outside)), int(np.sum(np.max(np.abs(c_model), axis=1) > 1e-9))
    return SpectrumComparison(freqs, c_model, c_fk, distance, leakage, *supports)


def _features(phi: np.ndarray, degrees) -> np.ndarray:
    """Real features ``1, cos(w . phi), sin(w . phi)``, ``|w_i| <= degrees[i]``, one per ``+-w``."""
    freqs = np.array(list(product(*[range(-k, k + 1) for k in degrees]))).reshape(-1, len(degrees))
    nonzero = freqs[np.any(freqs != 0, axis=1)]
    half = nonzero[nonzero[np.arange(len(nonzero)), np.argmax(nonzero != 0, axis=1)] > 0]
    arg = phi @ half.T
    return np.concatenate([np.ones((phi.shape[0], 1)), np.cos(arg), np.sin(arg)], axis=1)


def fourier_analysis(
    case: Case, model: SurrogateModel, params: SurrogateParams, train_indices, test_indices
) -> FourierAnalysis:
    """The Fourier view of a trained ``model``: least-squares floor and spectra against FK.

    The floor: least squares on the model's own Fourier features at ``train_indices``
    (scored on ``test_indices``); no model of this spectrum does better there.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.two_dof(2)
    >>> model, params = surrogate.load_pretrained(case)
    >>> f = fourier_analysis(case, model, params, np.arange(0, 256, 2), np.arange(1, 256, 2))
    >>> f.features, f.train_rmse < 1e-9, f.spectra[0].fk_support  # (2*4+1)(2*2+1)(2*1+1)**2
    ((405,), True, 12)
    """
    instance(model, "model", SurrogateModel, "qkinlib.surrogate.SurrogateModel")
    _check(case, model, params)
    sets = []
    for name, idx in (("train_indices", train_indices), ("test_indices", test_indices)):
        idx = check_indices(idx, name, size=case.grid.size, ndim=1, min_size=1)
        values = case.grid.decode(idx)
        sets.append((model._encode(case.grid, values), case.end_effectors(values)))
    (phi_tr, y_tr), (phi_te, y_te) = sets
    features, sq_tr, sq_te, arms = [], 0.0, 0.0, len(model.arms)
    for a in range(arms):
        cols, degrees = _inputs(model, a), _degrees(model, a)
        require_memory(16 * len(phi_tr) * int(np.prod([2 * k + 1 for k in degrees])), "features")
        f_tr, f_te = _features(phi_tr[:, cols], degrees), _features(phi_te[:, cols], degrees)
        coef, *_ = np.linalg.lstsq(f_tr, y_tr[:, a], rcond=None)
        sq_tr += np.mean(np.sum((f_tr @ coef - y_tr[:, a]) ** 2, axis=1))
        sq_te += np.mean(np.sum((f_te @ coef - y_te[:, a]) ** 2, axis=1))
        features.append(f_tr.shape[1])
    finite = model.length_encoding == "arccos" or all(s.kind == "angle" for s in model.inputs)
    spectra = tuple(_spectrum(model, params, a) for a in range(arms)) if finite else None
    rmse_tr, rmse_te = float(np.sqrt(sq_tr / arms)), float(np.sqrt(sq_te / arms))
    return FourierAnalysis(tuple(features), rmse_tr, rmse_te, spectra)
