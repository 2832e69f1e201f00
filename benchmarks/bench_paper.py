"""Benchmark: the paper scenario (10 s at 1 ms) co-simulated through the
three FMUs against the monolithic NumPy loop, side by side in one run.

    python benchmarks/bench_paper.py [--repeat N] [--models DIR]

Prints wall time (best and median of N alternating runs), real-time factor
and the co-simulation/monolithic ratio.
"""
from __future__ import annotations


from timing import benchmark_args, alternate, print_table

from mgsta_cosim import study
from mgsta_cosim.study import monolithic

STOP = 10.0


def main() -> None:
    args = benchmark_args(__doc__)
    cases = {
        "co-simulation (3 pythonfmu FMUs)": lambda: study.run(args.models, "paper", STOP),
        "monolithic NumPy loop": lambda: monolithic.simulate_closed_loop(STOP),
    }
    times = alternate(cases, args.repeat)
    print(f"paper scenario, {STOP:g} s simulated at h = 1 ms, {args.repeat} runs each")
    print_table(times, STOP)
    a, b = (min(t) for t in times.values())
    print(f"co-simulation / monolithic wall-time ratio (best): {a / b:.2f}")


if __name__ == "__main__":
    main()
