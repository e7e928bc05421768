"""Accuracy and speed of the QML surrogate on the three cases (issue: QML surrogate of FK).

For each case at ``--qubits`` per parameter: train from scratch (seeded), then print
held-out RMSE / max error (m), training wall time, the oracle confusion matrix over the
whole grid at the case's epsilon (and at a looser threshold, the analytic 0.1 %
quantile, where both oracles mark many points), the Fourier least-squares floor, the
spectrum distance to analytic FK, and the fast path's speed as a ratio to the defining
PennyLane circuit on the same points. Then the linear length encoding as an ablation
and the learned state preparation handed to ``qkinlib.search.grover``.

    .venv/bin/python benchmarks/surrogate_accuracy.py            # the report
    .venv/bin/python benchmarks/surrogate_accuracy.py --write-params   # also refresh the cache
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from qkinlib import cases
from qkinlib import surrogate as S
from qkinlib.search import grover

TARGET_RMSE_FRACTION = 0.01  # of the maximum reach
TARGET_TRAIN_SECONDS = 120.0
TARGET_AGREEMENT = 0.99


def max_reach(case) -> float:
    """Largest distance from an arm's base its tip can reach (m), over the arms."""
    reach = []
    for arm in case.arms:
        reach.append(
            sum(case.grid.axis(x).high if isinstance(x, str) else float(x) for x in arm.lengths)
        )
    return max(reach)


def peer_ratio(case, model, params, n=2048, seed=1):
    """Time ratio PennyLane default.qubit (broadcast) / fast numpy path on ``n`` points.

    Returns the ratio and the largest coordinate difference (m) between the two paths.
    """
    idx = np.random.default_rng(seed).integers(0, case.grid.size, n)
    values = case.grid.decode(idx)
    t = time.perf_counter()
    ref = model.positions(params, case.grid, values, method="pennylane")
    t_pl = time.perf_counter() - t
    t = time.perf_counter()
    fast = model.positions(params, case.grid, values)
    t_fast = time.perf_counter() - t
    return t_pl / t_fast, float(np.abs(ref - fast).max())


def run_case(case, args, write):
    model = S.build_model(case)
    n_train = min(args.train_size, case.grid.size // 2)
    n_test = min(args.test_size, case.grid.size - n_train)
    split = dict(train_size=n_train, test_size=n_test, seed=args.seed)
    result = S.train(model, case, steps=args.steps, **split)
    tr, te = result.train_indices, result.test_indices
    acc = S.accuracy(case, model, result.params, te)
    t = time.perf_counter()
    conf = S.oracle_confusion(case, model, result.params)
    t_conf = time.perf_counter() - t
    analytic = case.position_cost(case.grid.all_values())
    loose = float(np.quantile(analytic, 0.001))
    conf_loose = S.oracle_confusion(case, model, result.params, epsilon=loose)
    floor = S.fourier_analysis(case, model, result.params, tr, te)
    spectra = floor.spectra
    ratio, diff = peer_ratio(case, model, result.params)
    reach = max_reach(case)
    print(
        f"\n== {case.name} ({case.grid.num_qubits} qubits, {case.grid.size} grid points; {model})"
    )
    print(
        f"training: {n_train} points, {args.steps} Adam steps, seed {args.seed}: "
        f"{result.wall_time:.1f} s, "
        f"train RMSE {result.train_rmse:.3e} m"
    )
    print(
        f"held-out ({acc.points} points): RMSE {acc.rmse:.3e} m = "
        f"{acc.rmse / reach:.2e} of max reach "
        f"{reach:.1f} m; max error {acc.max_error:.3e} m"
    )
    for label, c in (("case epsilon", conf), ("0.1% quantile", conf_loose)):
        print(
            f"oracle at {label} {c.epsilon:.3e} m^2: both {c.both}, "
            f"surrogate only {c.surrogate_only}, "
            f"analytic only {c.analytic_only}, neither {c.neither}; agreement {c.agreement:.6f}"
        )
    print(f"whole-grid oracle sweep: {t_conf:.1f} s")
    print(
        f"Fourier floor ({'+'.join(map(str, floor.features))} features): "
        f"train {floor.train_rmse:.3e} m, held-out {floor.test_rmse:.3e} m "
        f"(the model: train {result.train_rmse:.3e} m, held-out {acc.rmse:.3e} m)"
    )
    for a, s in enumerate(spectra):
        print(
            f"arm {a}: FK support {s.fk_support} frequencies, model support {s.model_support}; "
            f"coefficient distance {s.coefficient_distance:.3e} m, "
            f"leakage outside FK spectrum {s.leakage:.3e} m"
        )
    print(
        f"fast path vs PennyLane default.qubit (broadcast), 2048 points: {ratio:.0f}x faster, "
        f"max diff {diff:.1e} m"
    )
    if write:
        path = result.save(
            trained_on_qubits=args.qubits,
            seed=args.seed,
            steps=args.steps,
            train_size=n_train,
            held_out_rmse=acc.rmse,
            held_out_max_error=acc.max_error,
        )
        print(f"parameters written to {path}")
    return model, result, acc, conf, reach


def ablation_linear(args):
    case = cases.two_dof(args.qubits)
    model = S.build_model(case, length_encoding="linear")
    split = dict(train_size=args.train_size, test_size=args.test_size, seed=args.seed)
    result = S.train(model, case, steps=args.steps, **split)
    tr, te = result.train_indices, result.test_indices
    acc = S.accuracy(case, model, result.params, te)
    floor = S.fourier_analysis(case, model, result.params, tr, te)
    conf = S.oracle_confusion(case, model, result.params)
    print("\n== ablation: two_dof with lengths encoded linearly onto [0, pi]")
    print(
        f"train RMSE {result.train_rmse:.3e} m, held-out RMSE {acc.rmse:.3e} m, "
        f"max {acc.max_error:.3e} m "
        f"({result.wall_time:.1f} s); Fourier floor "
        f"train {floor.train_rmse:.3e} m, held-out {floor.test_rmse:.3e} m; "
        f"oracle: both {conf.both}, "
        f"surrogate only {conf.surrogate_only}, analytic only {conf.analytic_only}"
    )


def state_preparation(case, model, params, args):
    cost = S.surrogate_cost(case, model, params)
    analytic = case.position_cost(case.grid.all_values())
    print(
        f"\n== learned state preparation A = prod RY on {case.grid.num_qubits} qubits ({case.name})"
    )
    candidates = [
        S.learn_state_preparation(cost, case.grid, temperature=t, seed=args.seed)
        for t in (0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
    ]
    for label, eps in (
        ("case epsilon", case.epsilon),
        ("0.1% quantile", float(np.quantile(analytic, 0.001))),
    ):
        mask, surrogate_mask = analytic <= eps, cost <= eps
        m, size = int(mask.sum()), case.grid.size
        # Choose the temperature by the surrogate's own oracle (no analytic knowledge).
        best = max(candidates, key=lambda a: a.good_probability(surrogate_mask))
        a = best.good_probability(mask)
        res_a = grover(
            cost, eps, case=case, state_preparation=best.to_search(), method="exact", seed=args.seed
        )
        res_u = grover(cost, eps, case=case, method="exact", seed=args.seed)
        print(
            f"{label} {eps:.3e} m^2: m = {m} of M = {size} (m/M = {m / size:.3e}); "
            f"T = {best.temperature} m^2 ({best.wall_time:.1f} s): "
            f"a = {a:.3e} = {a / (m / size) if m else float('nan'):.2f} x m/M"
        )
        print(
            f"   grover: uniform K = {res_u.iterations}, P = {res_u.success_probability:.3f}; "
            f"with A K = {res_a.iterations}, P = {res_a.success_probability:.3f}"
        )


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--qubits", type=int, default=5)
    parser.add_argument("--train-size", type=int, default=4096)
    parser.add_argument("--test-size", type=int, default=65536)
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--write-params", action="store_true", help="store the trained parameters in the cache"
    )
    args = parser.parse_args()
    start = time.perf_counter()
    results = {}
    for make in (cases.one_dof, cases.two_dof, cases.dual_arm):
        case = make(args.qubits)
        results[case.name] = (case, *run_case(case, args, args.write_params))
    ablation_linear(args)
    case, model, result, *_ = results["two_dof"]
    state_preparation(case, model, result.params, args)
    case, model, result, acc, conf, reach = results["two_dof"]
    print(f"\n== targets (two_dof at {args.qubits} qubits per parameter)")
    for name, ok, text in (
        (
            "held-out RMSE <= 1% of max reach",
            acc.rmse <= TARGET_RMSE_FRACTION * reach,
            f"{acc.rmse:.3e} m",
        ),
        (
            "training <= 2 min",
            result.wall_time <= TARGET_TRAIN_SECONDS,
            f"{result.wall_time:.1f} s",
        ),
        ("oracle agreement >= 99%", conf.agreement >= TARGET_AGREEMENT, f"{conf.agreement:.6f}"),
    ):
        print(f"{'MET ' if ok else 'MISSED'} {name}: {text}")
    print(f"total benchmark time {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
