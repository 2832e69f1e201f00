"""Benchmark of the compiled step loop and of FmuLibrary, side by side in one run.

    python benchmarks/bench_loop.py [--repeat N] [--models DIR]

1. Reuse: 100 runs of 0.1 s of the all-pythonfmu ClosedLoop.ssp, (a) as
   today, `simulate_system(path)` per run (the SSP unpacked, every FMU
   unpacked, loaded and removed per run), (b) the SSP opened once, the
   FMUs still loaded per run, (c) the SSP opened once and an FmuLibrary
   (each FMU unpacked and loaded once, a fresh instance per run).
2. The step loop, Python against compiled, per step: the pythonfmu closed
   loop (ClosedLoop.ssp, 2 s at 1 ms), and a chain of five of the tests'
   native C FMUs (integrator -> four gains with feedthrough, the last one
   fed back; 10 s at 1 ms), both algorithms.

Runs alternate between the contenders; best and median of N are printed.
"""
from __future__ import annotations

import statistics
import sys
from pathlib import Path

from timing import alternate, benchmark_args

from mgsta_cosim.cosim import (Component, Connection, FmuLibrary, open_ssp, simulate,
                               simulate_system)

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "cosim"))
from c_fmus import built_fmus  # noqa: E402  (the tests' C FMUs, built into a temporary folder)

RUNS, SHORT = 100, 0.1


def reuse_cases(ssp: Path, library: FmuLibrary, system) -> dict:
    """The three ways of doing RUNS runs of SHORT s (see the docstring)."""
    def fresh():
        for _ in range(RUNS):
            simulate_system(ssp, SHORT, 1e-3)

    def opened():
        for _ in range(RUNS):
            simulate_system(system, SHORT, 1e-3)

    def reused():
        for _ in range(RUNS):
            simulate_system(system, SHORT, 1e-3, library=library)

    return {f"{RUNS} x {SHORT} s, simulate_system(path)": fresh,
            f"{RUNS} x {SHORT} s, SSP opened once": opened,
            f"{RUNS} x {SHORT} s, opened once + FmuLibrary": reused}


def chain() -> tuple[list, list]:
    """int.x -> g1 -> g2 -> g3 -> g4 (feedthrough) -> int.u."""
    fmus = built_fmus()
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0})]
    comps += [Component(f"g{i}", fmus["Gain"], {"k": -0.9}) for i in range(1, 5)]
    links = [Connection("int.x", "g1.u")] + [Connection(f"g{i}.y", f"g{i + 1}.u")
                                            for i in range(1, 4)] + [Connection("g4.y", "int.u")]
    return comps, links


def print_steps(times: dict, steps: int) -> None:
    """Best and median per step (us) of each case."""
    print(f"{'case':<46}{'best (us/step)':>15}{'median':>10}")
    for name, t in times.items():
        print(f"{name:<46}{min(t) / steps * 1e6:>15.2f}{statistics.median(t) / steps * 1e6:>10.2f}")


def main() -> None:
    args = benchmark_args(__doc__)
    ssp = args.models / "ClosedLoop.ssp"
    with FmuLibrary() as library, open_ssp(ssp) as system:
        times = alternate(reuse_cases(ssp, library, system), args.repeat)
    print(f"{'case':<46}{'best (s)':>10}{'median (s)':>12}{'per run (ms)':>14}")
    for name, t in times.items():
        print(f"{name:<46}{min(t):>10.3f}{statistics.median(t):>12.3f}{min(t) / RUNS * 1e3:>14.2f}")
    print()
    cases = {f"pythonfmu ClosedLoop {alg}, {loop}":
             (lambda alg=alg, loop=loop: simulate_system(ssp, 2.0, 1e-3, algorithm=alg, loop=loop))
             for alg in ("gauss-seidel", "jacobi") for loop in ("python", "compiled")}
    print_steps(alternate(cases, args.repeat), 2000)
    print()
    comps, links = chain()
    cases = {f"native chain of 5 {alg}, {loop}":
             (lambda alg=alg, loop=loop: simulate(comps, links, 10.0, 1e-3, algorithm=alg,
                                                  loop=loop))
             for alg in ("gauss-seidel", "jacobi") for loop in ("python", "compiled")}
    print_steps(alternate(cases, args.repeat), 10000)


if __name__ == "__main__":
    main()
