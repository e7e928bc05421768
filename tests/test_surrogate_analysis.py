"""Whole-grid sweeps, the cost diagonal, the oracle confusion and the Fourier view."""

from itertools import product

import numpy as np
import pytest
from surrogate_support import exact_fk_params, make_case, random_params, trained

from qkinlib import cases
from qkinlib import surrogate as S
from qkinlib.surrogate.analysis import _degrees, _fk, _inputs, _spectrum


def _rough():  # deliberately short training: off by centimetres, so the oracles differ
    return trained("two_dof", 3, train_size=256, steps=40)


def _series(frequencies, coefficients, phi):
    return np.real(np.exp(1j * phi @ frequencies.T) @ coefficients)


def test_grid_sweeps_are_chunk_independent_and_equal_direct_evaluation():
    case, model, result, _ = _rough()
    whole = S.predict_grid(case, model, result.params)
    direct = model.positions(result.params, case.grid, case.grid.all_values())
    assert whole.shape == (case.grid.size, 1, 2)
    np.testing.assert_array_equal(
        whole, S.predict_grid(case, model, result.params, chunk_size=1000)
    )
    np.testing.assert_allclose(whole, direct, atol=1e-12, rtol=0)
    cost = S.surrogate_cost(case, model, result.params, chunk_size=777)
    np.testing.assert_allclose(cost, case.cost_from_positions(direct), atol=1e-12, rtol=0)


@pytest.mark.parametrize("make", [cases.one_dof, cases.two_dof, cases.dual_arm])
def test_surrogate_cost_with_exact_parameters_is_the_analytic_cost(make):
    case = make(3)
    model = S.build_model(case)
    cost = S.surrogate_cost(case, model, exact_fk_params(model))
    np.testing.assert_allclose(cost, case.cost.diagonal(), atol=1e-12, rtol=0)


def test_confusion_counts_equal_a_direct_count_and_lie_in_the_error_band():
    case, model, result, _ = _rough()
    values = case.grid.all_values()
    analytic = case.position_cost(values)
    predicted = model.positions(result.params, case.grid, values)
    surrogate = case.cost_from_positions(predicted)
    for eps in (case.epsilon, float(np.quantile(analytic, 0.02))):
        conf = S.oracle_confusion(case, model, result.params, epsilon=eps, chunk_size=1000)
        s, a = surrogate <= eps, analytic <= eps
        want = (np.sum(s & a), np.sum(s & ~a), np.sum(~s & a), np.sum(~s & ~a))
        assert (conf.both, conf.surrogate_only, conf.analytic_only, conf.neither) == want
        assert conf.size == case.grid.size and conf.agreement == pytest.approx(np.mean(s == a))
    assert conf.surrogate_only + conf.analytic_only > 0  # the rough model does disagree
    # | ||p_hat - t|| - ||p - t|| | <= ||p_hat - p||: a point changes side only that close
    p = case.end_effectors(values)
    err = np.linalg.norm(predicted - p, axis=-1).max()
    dist = np.linalg.norm(p[:, 0] - case.targets[0], axis=-1)
    tol = np.sqrt(float(np.quantile(dist**2, 0.02)))
    conf = S.oracle_confusion(case, model, result.params, epsilon=tol**2)
    assert conf.surrogate_only + conf.analytic_only <= np.sum(np.abs(dist - tol) <= err)


def test_trained_surrogate_oracle_agrees_at_the_case_epsilon():
    case, model, result, _ = trained("two_dof", 3, train_size=512, steps=1000)
    conf = S.oracle_confusion(case, model, result.params)
    assert conf.epsilon == case.epsilon and conf.agreement >= 0.99


@pytest.mark.parametrize("name", ["one_dof", "two_dof", "dual_arm"])
def test_spectra_reconstruct_model_and_fk_off_the_fft_grid(name):
    case = make_case(name, 3)
    model = S.build_model(case, layers=2)
    params = random_params(model, seed=11)
    phi = np.random.default_rng(0).uniform(0, np.pi, (25, len(model.inputs)))  # lengths in range
    for a in range(len(model.arms)):
        s = _spectrum(model, params, a)
        assert np.all(np.abs(s.frequencies) <= np.array(_degrees(model, a)))
        at = phi[:, _inputs(model, a)]
        want = model.positions_from_encoded(params, phi)[:, a]
        np.testing.assert_allclose(
            _series(s.frequencies, s.model_coefficients, at), want, atol=1e-10
        )
        z = model.decode_inputs(phi)  # FK from the case itself, at the decoded configurations
        values = np.zeros((25, len(case.grid.axes)))
        values[:, [case.grid.column(n) for n in model.input_names]] = z
        fk = case.end_effectors(values)[:, a]
        np.testing.assert_allclose(_fk(model, a, phi), fk, atol=1e-12)
        np.testing.assert_allclose(_series(s.frequencies, s.fk_coefficients, at), fk, atol=1e-10)
        # degree 1 in every encoded input (absolute link angles and length angles)
        assert np.abs(s.frequencies[np.max(np.abs(s.fk_coefficients), axis=1) > 1e-9]).max() == 1


def test_coefficient_distance_is_the_rms_difference_over_the_torus():
    case, model, result, _ = _rough()
    s = _spectrum(model, result.params, 0)
    # |f - g|^2 has degree 2K: its mean over 4K+1 equispaced angles per input is exact.
    axes = [2 * np.pi * np.arange(4 * k + 1) / (4 * k + 1) for k in _degrees(model, 0)]
    phi = np.array(list(product(*axes)))
    diff = model.positions_from_encoded(result.params, phi)[:, 0] - _fk(model, 0, phi)
    rms = np.sqrt(np.mean(np.sum(diff**2, axis=1)))
    assert s.coefficient_distance == pytest.approx(rms, rel=1e-9)
    assert 0 < s.leakage <= s.coefficient_distance
    assert s.fk_support == 12  # cos/sin of two link angles, each times (1, cos phi_l)


@pytest.mark.parametrize("encoding", ["arccos", "linear"])
def test_least_squares_floor_is_below_the_trained_model(encoding):
    kw = dict(train_size=512, steps=300, length_encoding=encoding)
    case, model, result, held_out = trained("two_dof", 3, **kw)
    floor = S.fourier_analysis(case, model, result.params, result.train_indices, held_out)
    assert floor.features == (405,)  # (2*4+1)(2*2+1)(2*1+1)(2*1+1)
    assert floor.train_rmse <= result.train_rmse + 1e-12
    if encoding == "arccos":
        assert floor.train_rmse < 1e-9 and len(floor.spectra) == 1  # FK lies in the span
    else:  # a linear length is no finite trigonometric polynomial
        assert floor.train_rmse > 1e-3 and floor.spectra is None


_CASE, _MODEL, _RESULT, _ = trained("two_dof", 3, train_size=256, steps=40)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: S.predict_grid(_CASE, _MODEL, _RESULT.params, chunk_size=0), "chunk_size"),
        (lambda: S.oracle_confusion(_CASE, _MODEL, _RESULT.params, epsilon=-1.0), "epsilon"),
        (lambda: S.surrogate_cost(cases.dual_arm(3), _MODEL, _RESULT.params), "lacks the axes"),
        (lambda: S.accuracy(_CASE, _MODEL, _RESULT.params, []), "indices"),
        (lambda: S.fourier_analysis(_CASE, _MODEL, _RESULT.params, [], [0]), "train_indices"),
    ],
)
def test_bad_evaluation_inputs(call, match):
    with pytest.raises(ValueError, match=match):
        call()
