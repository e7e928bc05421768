"""Shared, cached fixtures of the surrogate tests (small cases trained once per session)."""

from __future__ import annotations

from functools import cache

import numpy as np

from qkinlib import cases
from qkinlib import surrogate as S


def make_case(name: str, qubits: int):
    return getattr(cases, name)(qubits)


@cache
def trained(name, qubits, *, train_size, steps, seed=0, length_encoding="arccos", batch_size=128):
    """``(case, model, result, held_out)`` for a case trained from scratch (seeded)."""
    case = make_case(name, qubits)
    model = S.build_model(case, length_encoding=length_encoding)
    test_size = case.grid.size - train_size
    kw = dict(train_size=train_size, test_size=test_size, seed=seed, steps=steps)
    result = S.train(model, case, batch_size=batch_size, **kw)
    return case, model, result, result.test_indices


def random_params(model, seed: int = 0) -> S.SurrogateParams:
    """Generic (untrained, entangling) parameters: every gate and readout weight non-trivial."""
    rng = np.random.default_rng(seed)
    p = model.init_params(rng, scale=1.5)
    weights = tuple(rng.normal(size=w.shape) for w in p.weights)
    return S.SurrogateParams(p.angles, weights, tuple(rng.normal(size=b.shape) for b in p.bias))


def max_reach(case) -> float:
    """Largest tip distance from its base (m) over the case's arms."""
    return max(
        sum(case.grid.axis(x).high if isinstance(x, str) else float(x) for x in arm.lengths)
        for arm in case.arms
    )


def exact_fk_params(model) -> S.SurrogateParams:
    """Parameters realizing analytic FK: entanglers off, sin copies offset by pi/2.

    With l = c + r <Z_len>: x = sum_k (c_k Z_cos + r_k Z_len Z_cos), y = -sum_k (c_k Z_sin + ...).
    """
    angles, weights, bias = [], [], []
    for circuit in model.arms:
        arm, links = circuit.arm, len(circuit.arm.angles)
        t = np.zeros((model.layers, circuit.params_per_layer))
        t[0, 1 : 2 * links : 2] = np.pi / 2
        w = np.zeros((2, len(circuit.observables)))
        length_wire = 2 * links
        for k, length in enumerate(arm.lengths):
            cos_w, sin_w = 2 * k, 2 * k + 1
            c = float(length) if not isinstance(length, str) else None
            if c is None:
                spec = model.inputs[model.input_names.index(length)]
                c, r = (spec.low + spec.high) / 2, (spec.high - spec.low) / 2
                w[0, circuit.observables.index(tuple(sorted((length_wire, cos_w))))] += r
                w[1, circuit.observables.index(tuple(sorted((length_wire, sin_w))))] -= r
                length_wire += 1
            w[0, circuit.observables.index((cos_w,))] += c
            w[1, circuit.observables.index((sin_w,))] -= c
        angles.append(t)
        weights.append(w)
        bias.append(np.array(arm.base, dtype=float))
    return S.SurrogateParams(tuple(angles), tuple(weights), tuple(bias))
