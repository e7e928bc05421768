"""Classical methods against Grover search on the same targets, as ratios from one run.

Everything runs through :mod:`qkinlib.comparison`, the functions chapter 7 calls, here at
full size (chapter 7 runs the 2R arm at 5 and the dual arm at 8 qubits per parameter to
stay within its time budget):

* ``compare`` -- closed form, convex relaxation, BFGS, Nelder-Mead, PSO, exhaustive
  search and Grover (m known, BBHT, per arm for the dual arm) on ``--targets`` shared
  random reachable targets per case, at ``--qubits`` per parameter;
* ``chain_scaling`` -- planar chains of 2..``--max-links`` links at fixed reach fractions;
* ``search_spread`` -- 10 targets per case, and the tolerance from
  1 to 5 mm, at 9 qubits per parameter;
* ``emulated_spread`` -- the emulated 4-qubit instance over ``--seeds`` transpiler seeds
  on four device models, with Wilson intervals.

Printed ratios (peer over Grover, measured in this run; > 1 means Grover is ahead):
``work``: median classical evaluations per solve over median Grover queries per solve;
``time``: median classical wall time over the median simulated Grover solve (simulation
on this machine, not hardware). OPENBLAS_NUM_THREADS is set to 1 before numpy.

Usage: ``python benchmarks/classical_vs_grover.py [--quick] [--targets 50] [--qubits 9]
[--max-links 7] [--seeds 10] [--skip-two-dof] [--seed 2026]``. ``--quick`` runs the sizes
chapter 7 runs (seconds); the full run counts ``m`` at 36 qubits for every 2R target (tens
of seconds each here, until the structured counter is fast) and takes tens of minutes.
"""

from __future__ import annotations

import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"  # must precede the first numpy import

import argparse
import time

from qkinlib import cases
from qkinlib import hardware as hw
from qkinlib.comparison import chain_scaling, compare, emulated_spread, search_spread
from qkinlib.report import markdown_table, timed

PAGE_QUBITS = {"one_dof": 9, "two_dof": 5, "dual_arm": 8}  # what chapter 7 runs
DEVICES = ("ibm_brisbane", "ibm_kyiv", "ibm_torino", "ibm_nairobi")
TOLERANCES = (1e-3, 2e-3, 3e-3, 4e-3, 5e-3)  # m: the paper's 1-5 mm
HARDWARE_SEED = 7  # chapter 8's transpiler seed
PEERS = ("closed form", "convex relaxation", "BFGS", "Nelder-Mead", "PSO", "exhaustive grid search")


def section(title: str) -> None:
    print(f"\n## {title}\n", flush=True)


def comparisons(args) -> None:
    for name in ("one_dof", "two_dof", "dual_arm"):
        if name == "two_dof" and args.skip_two_dof:
            continue
        q = PAGE_QUBITS[name] if args.quick else args.qubits
        case = getattr(cases, name)(q)
        c, seconds = timed(compare, case, n_targets=args.targets, seed=args.seed)
        section(f"{name}, {case.num_qubits} qubits, {args.targets} targets ({seconds:.0f} s)")
        print(markdown_table(c.rows()).data)
        grover = c.summary("Grover (m known)")
        ratios = [
            {
                "peer / Grover": p,
                "work": c.summary(p).median_work / grover.median_work,
                "time": c.summary(p).median_time / grover.median_time,
            }
            for p in PEERS
        ]
        print("\n" + markdown_table(ratios).data)
        print(f"\ntargets without a grid point within tolerance: {c.unmarked_targets}")


def chains(args) -> None:
    links = tuple(range(2, (5 if args.quick else args.max_links) + 1))
    s, seconds = timed(chain_scaling, links, (0.3, 0.6, 0.9), qubits_per_joint=4, seed=args.seed)
    section(f"planar chains, 4 qubits per joint ({seconds:.0f} s)")
    print(markdown_table(s.rows()).data)


def spreads(args) -> None:
    q_two = 6 if args.quick else 9
    for kind, q in (("one_dof", 9), ("two_dof", q_two), ("dual_arm", 9)):
        if kind == "two_dof" and args.skip_two_dof:
            continue
        t0 = time.perf_counter()
        case = getattr(cases, kind)(q)
        s = search_spread(case, instances=10, instance_seed=args.seed, seed=args.seed)
        section(
            f"{kind}: 10 targets at {q} qubits per parameter ({time.perf_counter() - t0:.0f} s)"
        )
        print(markdown_table(s.rows()).data)
        sweep = search_spread(case, tolerances=TOLERANCES, seed=args.seed)
        print("\n" + markdown_table(sweep.rows()).data)


def emulation(args) -> None:
    names = DEVICES[:1] + DEVICES[-1:] if args.quick else DEVICES
    seeds = range(HARDWARE_SEED, HARDWARE_SEED + (3 if args.quick else args.seeds))
    runs, seconds = timed(emulated_spread, [hw.emulated_device(n) for n in names], seeds)
    section(f"emulated 4-qubit instance, {len(runs)} runs ({seconds:.0f} s)")
    rows = [
        {
            "device": r.device,
            "seed": r.seed,
            "two-qubit gates": r.two_qubit_gates,
            "raw": r.raw,
            "raw 95 %": f"{r.raw_interval[0]:.3f}-{r.raw_interval[1]:.3f}",
            "mitigated": r.mitigated,
        }
        for r in runs
    ]
    print(markdown_table(rows).data)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--quick", action="store_true", help="the sizes chapter 7 runs")
    p.add_argument("--targets", type=int, default=50)
    p.add_argument("--qubits", type=int, default=9, help="qubits per parameter (full run)")
    p.add_argument("--max-links", type=int, default=7)
    p.add_argument("--seeds", type=int, default=10, help="transpiler seeds per device")
    p.add_argument("--skip-two-dof", action="store_true", help="skip the 36-qubit 2R counts")
    p.add_argument("--seed", type=int, default=2026)
    args = p.parse_args()
    for step in (comparisons, chains, spreads, emulation):
        step(args)


if __name__ == "__main__":
    main()
