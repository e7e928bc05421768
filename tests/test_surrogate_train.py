"""Training from scratch against analytic FK, the Fig. 3 ansatz, determinism, parameter files."""

import numpy as np
import pytest
from surrogate_support import max_reach, random_params, trained

from qkinlib import cases
from qkinlib import surrogate as S
from qkinlib.surrogate.train import TrainingResult


def test_two_dof_retrained_from_scratch_meets_the_accuracy_target():
    case, model, result, held_out = trained("two_dof", 3, train_size=512, steps=1000)
    acc = S.accuracy(case, model, result.params, held_out)
    assert acc.points == case.grid.size - 512
    assert np.intersect1d(held_out, result.train_indices).size == 0
    # The target, and the oracle's tolerance for every held-out point.
    assert acc.rmse <= 0.01 * max_reach(case) and acc.max_error < case.tolerance
    values = case.grid.decode(held_out)  # the accuracy summary against a direct evaluation
    err = np.linalg.norm(
        model.positions(result.params, case.grid, values) - case.end_effectors(values), axis=-1
    )
    assert acc.rmse == pytest.approx(np.sqrt(np.mean(err**2)))
    assert acc.max_error == pytest.approx(err.max())
    h = result.loss_history
    assert h.shape == (1000,) and h[-50:].mean() < 1e-3 * h[:50].mean()
    # the readout is the least-squares optimum on the training set
    values = case.grid.decode(result.train_indices)
    e = model._features(result.params.angles, model.encode(case.grid, values))[0]
    a = np.concatenate([e, np.ones((len(e), 1))], axis=1)
    y = case.end_effectors(values)[:, 0]
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    assert result.train_rmse <= np.sqrt(np.mean(np.sum((a @ coef - y) ** 2, axis=1))) + 1e-9


def test_training_is_seeded():
    case = cases.one_dof(3)
    model = S.build_model(case)
    a, b, c = (
        S.train(model, case, train_size=32, steps=30, seed=s, batch_size=16) for s in (5, 5, 6)
    )
    np.testing.assert_array_equal(a.params.angles[0], b.params.angles[0])
    np.testing.assert_array_equal(a.loss_history, b.loss_history)
    assert not np.array_equal(a.params.angles[0], c.params.angles[0])


def test_ansatz_training_lowers_the_loss_and_predicts_positions():
    case = cases.one_dof(2)
    ansatz = S.build_model(case, circuit="fig3", layers=2)
    fit = S.train(ansatz, case, indices=np.arange(16), steps=150, batch_size=64, seed=0)
    assert fit.loss_history[-10:].mean() < fit.loss_history[:10].mean()
    p = S.predict_grid(case, ansatz, fit.params)
    assert p.shape == (16, 1, 2) and np.isfinite(fit.train_rmse) and fit.wall_time > 0
    acc = S.accuracy(case, ansatz, fit.params, np.arange(16))
    assert acc.rmse == pytest.approx(fit.train_rmse, rel=1e-9)


def test_save_load_round_trip_and_wrong_shape(tmp_path):
    case = cases.two_dof(3)
    model = S.build_model(case)
    params = random_params(model, seed=2)
    result = TrainingResult(model, params, None, 0.0, 0.0, 0, 0, 0.0, 0, None, None)
    path = result.save(tmp_path / "p.npz", note="test")
    _, loaded = S.load_pretrained(case, path=path)
    for p in loaded.arrays():
        np.testing.assert_array_equal(loaded.arrays()[p], params.arrays()[p])
    assert str(np.load(path)["metadata"]) == '{"note": "test"}'
    for other, kw in ((cases.dual_arm(3), {}), (case, {"layers": 2}), (cases.one_dof(3), {})):
        with pytest.raises(ValueError, match="another model shape"):
            S.load_pretrained(other, path=path, **kw)
    with pytest.raises(ValueError, match="is not a parameter file"):
        S.load_pretrained(case, path=tmp_path / "missing.npz")
    with pytest.raises(ValueError, match=".npz"):
        result.save(tmp_path / "p.txt")


@pytest.mark.parametrize("make", [cases.one_dof, cases.two_dof, cases.dual_arm])
def test_committed_parameters_load_and_are_accurate_at_nine_qubits(make):
    # Stored from a 5-qubit training; the model is continuous, so it serves 9 qubits.
    case = make(9)
    model, params = S.load_pretrained(case)
    idx = np.random.default_rng(0).integers(0, case.grid.size, 2000)
    assert S.accuracy(case, model, params, idx).max_error < case.tolerance


_C = cases.one_dof(3)
_M = S.build_model(_C)


@pytest.mark.parametrize(
    "call, error, match",
    [
        (
            lambda: S.train(_M, _C, indices=[1.5, 2.7], steps=1),
            TypeError,
            "indices must be an array of integers",
        ),
        (
            lambda: S.train(_M, cases.two_dof(2), train_size=8, steps=1),
            ValueError,
            "case 'two_dof' does not fit the model",
        ),
        (lambda: S.train(_M, _C, steps=0), ValueError, "steps"),
        (lambda: S.train(_M, _C, indices=[1, 2], test_size=3), ValueError, "test_size"),
        (lambda: S.train("model", _C), TypeError, "model"),
        (
            lambda: S.train(
                S.build_model(cases.two_dof(9)), cases.two_dof(9), train_size=10**9, steps=1
            ),
            ValueError,
            "train_size=1000000000 configurations needs",
        ),
        (
            lambda: S.train(_M, _C, train_size=8, steps=10**10),
            ValueError,
            r"steps=10000000000.*budget.limit",
        ),
    ],
)
def test_bad_training_is_refused_before_it_starts(call, error, match):
    with pytest.raises(error, match=match):
        call()
