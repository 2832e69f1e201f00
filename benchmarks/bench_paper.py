"""Benchmark: the paper scenario (10 s at 1 ms) co-simulated through the
three FMUs against the monolithic NumPy loop, side by side in one run.

    python benchmarks/bench_paper.py [--repeat N] [--models DIR]

Prints wall time (best and median of N alternating runs), real-time factor
and the co-simulation/monolithic ratio.
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from mgsta_cosim import build, monolithic, study

STOP = 10.0


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--models", type=Path, default=Path("models"))
    args = ap.parse_args()
    build.build_all(args.models, force=False)
    cases = {
        "co-simulation (3 FMUs, fmpy master)": lambda: study.run(args.models, "paper", STOP),
        "monolithic NumPy loop": lambda: monolithic.simulate_closed_loop(STOP),
    }
    times = {name: [] for name in cases}
    for _ in range(args.repeat):
        for name, fn in cases.items():  # alternate so load affects both alike
            times[name].append(timed(fn))
    print(f"paper scenario, {STOP:g} s simulated at h = 1 ms, {args.repeat} runs each")
    print(f"{'case':<38}{'best (s)':>10}{'median (s)':>12}{'RTF (best)':>12}")
    for name, t in times.items():
        print(f"{name:<38}{min(t):>10.3f}{statistics.median(t):>12.3f}{STOP / min(t):>12.2f}")
    a, b = (min(t) for t in times.values())
    print(f"co-simulation / monolithic wall-time ratio (best): {a / b:.2f}")


if __name__ == "__main__":
    main()
