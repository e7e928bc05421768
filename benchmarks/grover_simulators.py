"""Grover simulators against the fastest peers and a memory-bandwidth floor; the exact count.

**1. Simulators** (:func:`qkinlib.search.peers.time_simulators`). For N = 16, 18, ..., 24
qubits, one random marked set of ``2**N / 4096`` states, ``K = 50`` iterations from the
uniform start, the outcome distribution checked against the exact one, on

* Qulacs gate level (the paper's simulator: diagonal oracle, diffusion from H, X and a
  multi-controlled Z), PennyLane ``lightning.qubit`` (sparse diagonal oracle,
  ``GroverOperator``), Qiskit Aer (``grover_operator`` of a ``DiagonalGate``, transpiled
  once, K copies);
* qkinlib's ``statevector`` and ``exact`` methods;
* the floor: one in-place numpy pass over a float64 vector of ``2**N`` per iteration.

Aer runs up to ``--max-aer-qubits`` (22): it keeps the ``2**N`` diagonal entries as Python
numbers in every copy of the operator (about 6 GB at 24 qubits, K = 4). Above
``--full-k-qubits`` (20) the three gate-level peers run ``--peer-iterations`` (4)
iterations and their time per iteration is measured on those; the search time at K = 50
is then set-up + 50 x per iteration (column K run). Targets of issue 16, checked at 20
qubits: statevector >= 100x faster than Qulacs gate level, and within 3x of the floor
per iteration.

**2. Exact counting at the paper's scale.** The structured count of the 2R marked set
(``two_dof()``, 2**27 slices of 512 first-joint levels): wall time, how many slices the
band visits, what each stage costs, and how that compares with one plain numpy pass
over arrays of 2**27 slices.

**3. The paper's 36-qubit grids** end to end with the exact method.

Threads: OMP_NUM_THREADS (Qulacs, Lightning) and Aer's threads default to 1, the same as
qkinlib's single-threaded numpy (``--threads`` changes all of them). Usage:
``python benchmarks/grover_simulators.py [--min-qubits 16] [--max-qubits 24]
[--peer-iterations 4] [--max-aer-qubits 22] [--threads 1] [--skip-simulators]
[--skip-count] [--skip-36]``; about 10 minutes on
2 idle cores with the defaults.
"""

from __future__ import annotations

import argparse
import os
import sys


def _threads_from_argv() -> str:
    for i, a in enumerate(sys.argv):
        if a == "--threads" and i + 1 < len(sys.argv):
            return sys.argv[i + 1]
        if a.startswith("--threads="):
            return a.split("=", 1)[1]
    return "1"


os.environ["OMP_NUM_THREADS"] = _threads_from_argv()  # before Qulacs / Lightning load
os.environ["OPENBLAS_NUM_THREADS"] = "1"

import math  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from qkinlib import cases  # noqa: E402
from qkinlib.report import best_of, markdown_table  # noqa: E402
from qkinlib.search import grover, marked_set, peers  # noqa: E402
from qkinlib.search.counting import SLICES_PER_BLOCK, ArcCounter  # noqa: E402

SHOTS = 1024


def simulators(args) -> None:
    print(
        f"## 1. Simulators: 2**N / {peers.FRACTION} marked states, K = 50, threads = "
        f"{args.threads} (OMP_NUM_THREADS={os.environ['OMP_NUM_THREADS']})\n"
    )
    at, timings = {}, []
    for n in range(args.min_qubits, args.max_qubits + 1, 2):
        k_peer = None if n <= args.full_k_qubits else args.peer_iterations
        names = [s for s in peers.SIMULATORS if s != "aer" or n <= args.max_aer_qubits]
        for t in peers.time_simulators(
            n,
            simulators=names,
            peer_iterations=k_peer,
            repeat=3 if n <= 18 else 1,
            threads=args.threads,
        ):
            at[n, t.simulator] = t
            timings.append(t)
        print(f"  N = {n} done", file=sys.stderr)
    print(markdown_table(peers.table_rows(timings)).data)
    print(
        "\ntimes in s; per iteration = (time with K run iterations - time with 0) / K run;\n"
        "/ floor = per iteration over one in-place numpy pass over a float64 state;\n"
        "the search is measured where K run = 50, else set-up + 50 x per iteration;\n"
        "max deviation = max |p - p_exact| of the outcome distribution after K run iterations."
    )
    _targets(at, args)


def _targets(at, args) -> None:
    if (20, "qulacs") not in at:
        return
    q, sv = at[20, "qulacs"], at[20, "statevector"]
    speedup = q.search_seconds / sv.search_seconds
    per_it = q.per_iteration / sv.per_iteration
    print(
        f"\nTargets at 20 qubits: statevector {speedup:.0f}x faster than Qulacs gate level "
        f"over the search ({per_it:.0f}x per iteration; target >= 100x: "
        f"{'met' if speedup >= 100 else 'NOT met'}); statevector {sv.floor_ratio:.2f}x the "
        f"floor per iteration (target <= 3x: {'met' if sv.floor_ratio <= 3 else 'NOT met'})."
    )


def count(args) -> None:
    case = cases.two_dof(9)
    eps = case.epsilon
    slices = 1 << 27
    print(f"\n## 2. Exact count of the 2R marked set, 9 qubits per parameter ({slices:,} slices)\n")
    found = {}
    t_count = best_of(lambda: found.update(m=marked_set(case, eps)), repeat=3)
    ctx = ArcCounter.build(case, eps)
    found_band = {}
    t_band = best_of(lambda: found_band.update(b=ctx.band()), repeat=3)
    band = found_band["b"]
    size = band.num_candidates

    def arcs():
        for b in range(band.num_blocks):
            ctx.count(*band.candidates(b))

    t_slices = best_of(arcs, repeat=3)
    sample = 8  # blocks of the old path (every slice), extrapolated to all 512
    t_every = best_of(lambda: [ctx.count(ctx.all_slices(b)) for b in range(sample)], repeat=1)
    t_every *= (slices // SLICES_PER_BLOCK) / sample
    t_pass, t_geometry = _numpy_passes(case)
    rows = [
        ("structured count (band + arcs), as marked_set runs it", t_count),
        ("of which the band: 2**18 (theta2, l1) quadratics in l2", t_band),
        (f"of which the arcs of the {size:,} slices in the band", t_slices),
        ("every slice through the arc logic (the previous count)", t_every),
        ("one numpy pass over a float64 array of 2**27 slices (x + 1.0)", t_pass),
        ("numpy |w|^2 = l1^2 + l2^2 + 2 l1 l2 cos(theta2) on all 2**27 slices", t_geometry),
    ]
    table = [
        {"stage": s, "time [s]": t, "slices per s": slices / t, "vs count": t / t_count}
        for s, t in rows
    ]
    print(markdown_table(table).data)
    m = found["m"].count
    print(
        f"\nm = {m:,} marked of 2**36; the band keeps {size / slices:.2%} of the slices. "
        f"The count takes {t_count / t_pass:.1f}x the time of one trivial numpy pass over "
        f"2**27 float64 values and {t_count / t_geometry:.1f}x that of |w|^2 on every slice; "
        f"{t_every / t_count:.0f}x less than sending every slice through the arc logic. What "
        f"bounds it is the exact work on the candidate slices (decoding, kinematics, and the "
        f"sweep's own cost at the grid points around each arc end): "
        f"{size / t_slices:.3g} slices in the band per s."
    )


def _numpy_passes(case) -> tuple[float, float]:
    """One trivial pass, and |w|^2 of every slice, over 2**27 slices in blocks of 2**18."""
    grid = case.grid
    t2, l1, l2 = (grid.axis(a).values for a in ("theta2", "l1", "l2"))
    out = np.empty((512, 512))
    block = np.ones(SLICES_PER_BLOCK)

    def trivial():
        for _ in range(512):
            np.add(block, 1.0, out=out.reshape(-1))

    def geometry():
        ll = l1[:, None] * l2[None, :]
        sq = l1[:, None] ** 2 + l2[None, :] ** 2
        for c in np.cos(t2):
            np.multiply(ll, 2.0 * c, out=out)
            np.add(out, sq, out=out)

    return best_of(trivial, repeat=3), best_of(geometry, repeat=3)


def paper_grids(args) -> None:
    print("\n## 3. Exact method on the paper's 36-qubit grids, epsilon = (5 mm)^2\n")
    rows = []
    for factory in (cases.two_dof, cases.dual_arm):
        case = factory()
        r = grover(case, case.epsilon, method="exact", shots=SHOTS, seed=1)
        rows.append(
            {
                "case": case.name,
                "N": r.num_qubits,
                "m": r.marked_count,
                "counted by": r.marking_method,
                "count [s]": r.marking_time,
                "K": r.iterations,
                "P_K": r.success_probability,
                "verified shots": r.verified_shots,
                "best e_actual [mm]": r.verification_error * 1e3,
                "total [s]": r.wall_time,
                "classical M/m": r.classical_random_queries,
            }
        )
    print(markdown_table(rows).data)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--min-qubits", type=int, default=16)
    parser.add_argument("--max-qubits", type=int, default=24)
    parser.add_argument("--full-k-qubits", type=int, default=20)
    parser.add_argument("--peer-iterations", type=int, default=4)
    parser.add_argument(
        "--max-aer-qubits",
        type=int,
        default=22,
        help="largest N for Aer (it holds the diagonal as Python numbers in every copy: "
        "about 6 GB at 24 qubits)",
    )
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--skip-simulators", action="store_true")
    parser.add_argument("--skip-count", action="store_true")
    parser.add_argument("--skip-36", action="store_true", help="skip the 36-qubit exact runs")
    args = parser.parse_args()
    if not 12 <= args.min_qubits <= args.max_qubits <= 26:
        parser.error("need 12 <= --min-qubits <= --max-qubits <= 26")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(f"# Grover simulators ({os.cpu_count()} cores, 1-minute load {load:.1f} at start)\n")
    start = time.perf_counter()
    if not args.skip_simulators:
        simulators(args)
    if not args.skip_count:
        count(args)
    if not args.skip_36:
        paper_grids(args)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    print(
        f"\nfinished in {time.perf_counter() - start:.0f} s (1-minute load {load:.1f} at the end)"
    )


if __name__ == "__main__":
    main()
