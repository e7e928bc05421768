"""Training against analytic FK (Adam, least-squares readout per batch); parameter files."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import budget
from ..budget import require_memory
from ..cases import Case
from ..validation import indices as check_indices
from ..validation import instance, integer, real
from ..validation import path as check_path
from .model import PaperAnsatz, SurrogateModel, SurrogateParams, _check_case, _readout, build_model

PARAMS_DIR = Path(__file__).parent / "params"
_SECONDS_PER_AMPLITUDE_GATE = 2e-7  # one gate on one amplitude of one point, forward + backward


@dataclass(frozen=True, eq=False)
class TrainingResult:
    """Outcome of :func:`train`: ``loss_history`` (m^2 per step), ``train_rmse`` (m), etc."""

    model: SurrogateModel | PaperAnsatz
    params: SurrogateParams
    loss_history: np.ndarray
    train_rmse: float
    wall_time: float
    steps: int
    batch_size: int
    learning_rate: float
    seed: int
    train_indices: np.ndarray
    test_indices: np.ndarray

    def save(self, path=None, **metadata) -> Path:
        """Write params, model shape and JSON ``metadata`` (default: the shipped ``.npz``)."""
        instance(self.model, "model", SurrogateModel, "qkinlib.surrogate.SurrogateModel")
        default = PARAMS_DIR / f"{self.model.case_name}.npz"
        target = default if path is None else check_path(path, "path")
        if target.suffix != ".npz":
            raise ValueError(f"path: parameter files end in .npz, got {target.name!r}")
        try:
            text = json.dumps(metadata)
        except TypeError as exc:
            raise TypeError(f"metadata must be JSON-serialisable: {exc}") from None
        target.parent.mkdir(parents=True, exist_ok=True)
        np.savez(target, spec=json.dumps(self.model.spec()), metadata=text, **self.params.arrays())
        return target


def _split(grid, train_size: int, test_size: int, seed: int):
    total = train_size + test_size
    require_memory(8 * min(grid.size, 4 * total), f"train_size + test_size = {total} indices")
    rng = np.random.default_rng(seed)
    if grid.size <= 1 << 24:
        pick = rng.permutation(grid.size)[:total]
    else:  # collisions are rare; draw a few extra and keep the first unique ones
        draw = rng.integers(0, grid.size, size=2 * total, dtype=np.int64)
        _, first = np.unique(draw, return_index=True)
        pick = draw[np.sort(first)][:total]
    pick = pick.astype(np.int64)
    return pick[:train_size], pick[train_size:]


def _require_training(model, points: int, steps: int, batch: int) -> None:
    arms = model.arms if isinstance(model, SurrogateModel) else ()
    widest = max([1 << a.num_wires for a in arms] or [1 << model.num_qubits])
    work = sum(model.layers * a.params_per_layer * (1 << a.num_wires) for a in arms)
    work = work or model.num_angles * widest
    what = f"training on train_size={points} configurations"
    require_memory(points * (4 * 8 * widest + 16 * 8 + 64), what)
    seconds = (steps * batch + points) * work * _SECONDS_PER_AMPLITUDE_GATE
    budget.require_time(seconds, f"training with steps={steps} on {points} configurations")


def train(
    model: SurrogateModel | PaperAnsatz,
    case: Case,
    *,
    train_size: int = 4096,
    test_size: int = 0,
    indices=None,
    seed: int = 0,
    steps: int = 1500,
    batch_size: int = 256,
    learning_rate: float = 0.05,
    init_scale: float = 0.1,
) -> TrainingResult:
    """Train ``model`` (of :func:`build_model` for ``case``) against analytic FK by Adam.

    On ``train_size`` random grid points, ``test_size`` others held out, or on ``indices``;
    ``seed`` seeds the points, the angles ``N(0, init_scale)`` rad and the mini-batches.

    Examples
    --------
    >>> from qkinlib import cases
    >>> case = cases.one_dof(2)
    >>> r = train(build_model(case), case, train_size=12, test_size=4, steps=20, seed=0)
    >>> r.train_indices.shape, r.test_indices.shape, bool(r.loss_history[-1] < r.loss_history[0])
    ((12,), (4,), True)
    """
    instance(model, "model", (SurrogateModel, PaperAnsatz), "qkinlib.surrogate.SurrogateModel")
    _check_case(model, case)
    seed = integer(seed, "seed", low=0)
    steps = integer(steps, "steps", low=1)
    batch_size = integer(batch_size, "batch_size", low=1, high=1 << 31)
    learning_rate = real(learning_rate, "learning_rate", low=0.0, low_open=True)
    init_scale = real(init_scale, "init_scale", low=0.0, unit="rad")
    test_size = integer(test_size, "test_size", low=0, high=max(case.grid.size - 2, 0))
    test = np.empty(0, dtype=np.int64)
    if indices is None:
        train_size = integer(train_size, "train_size", low=2, high=1 << 62)
        n = min(train_size, case.grid.size - test_size)
        _require_training(model, n, 1, 1)
        indices, test = _split(case.grid, n, test_size, seed)
    elif test_size:
        raise ValueError("test_size: give indices or test_size, not both")
    idx = check_indices(indices, "indices", size=case.grid.size, ndim=1, min_size=2)
    batch = min(batch_size, len(idx))
    _require_training(model, len(idx), steps, batch)
    values = case.grid.decode(idx)
    y = case.end_effectors(values)
    phi = model._encode(case.grid, values) if isinstance(model, SurrogateModel) else idx
    rng = np.random.default_rng(seed)
    start = model._init(rng, init_scale)

    t0 = time.perf_counter()
    x = np.concatenate([t.ravel() for t in start.angles])
    m, v, history = np.zeros_like(x), np.zeros_like(x), np.empty(steps)
    for s in range(steps):  # Adam, the step cosine-decayed from lr to lr / 100
        pick = rng.choice(len(idx), size=batch, replace=False)
        history[s], g = model._loss_grad(x, phi[pick], y[pick])
        m = 0.9 * m + (1 - 0.9) * g
        v = 0.999 * v + (1 - 0.999) * g * g
        rate = learning_rate * (0.01 + 0.99 * 0.5 * (1 + np.cos(np.pi * s / steps)))
        x -= rate * (m / (1 - 0.9 ** (s + 1))) / (np.sqrt(v / (1 - 0.999 ** (s + 1))) + 1e-8)
    angles = model._unflatten(x)
    readouts = [_readout(e, y[:, a]) for a, e in enumerate(model._features(angles, phi))]
    sq = sum(np.mean(np.sum(r * r, axis=1)) / len(readouts) for _, _, r in readouts)
    params = SurrogateParams(angles, *(tuple(r[i] for r in readouts) for i in (0, 1)))
    run = (time.perf_counter() - t0, steps, batch, learning_rate, seed, idx, test)
    return TrainingResult(model, params, history, float(np.sqrt(sq)), *run)


def load_pretrained(case: Case, *, layers: int = 1, length_encoding: str = "arccos", path=None):
    """``(model, params)`` for ``case`` from its parameter file (``ValueError`` if absent).

    ``path`` defaults to the shipped ``params/<case.name>.npz`` (any grid with the same
    bounds); ``layers`` and ``length_encoding`` as in :func:`build_model`.

    Examples
    --------
    >>> from qkinlib import cases, surrogate
    >>> case = cases.two_dof(2)
    >>> model, params = load_pretrained(case)
    >>> acc = surrogate.accuracy(case, model, params, np.arange(case.grid.size))
    >>> acc.points, acc.max_error < 1e-5
    (256, True)
    """
    model = build_model(case, layers=layers, length_encoding=length_encoding)
    p = PARAMS_DIR / f"{case.name}.npz" if path is None else check_path(path, "path")
    try:
        with np.load(p, allow_pickle=False) as f:
            stored = json.loads(str(f["spec"]))
            arrays = {k: np.array(f[k]) for k in f.files if k not in ("spec", "metadata")}
    except (OSError, ValueError, KeyError) as exc:
        raise ValueError(f"path {str(p)!r} is not a parameter file of train(): {exc}") from None
    want = model.spec()
    if stored != want:
        diff = sorted(k for k in set(stored) | set(want) if stored.get(k) != want.get(k))
        raise ValueError(
            f"{p.name} holds parameters of another model shape (differs in {diff}): "
            f"file {[stored.get(k) for k in diff]} vs model {[want.get(k) for k in diff]}"
        )
    arms = range(len(model.arms))
    parts = [[arrays.get(f"{k}_{a}") for a in arms] for k in ("angles", "weights", "bias")]
    params = SurrogateParams(*(tuple(p) for p in parts))
    model.check_params(params)
    return model, params
