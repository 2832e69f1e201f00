"""Benchmark: the native (C) against the Python (pythonfmu) MGSTA controller
FMU, side by side in one run.

    python benchmarks/bench_controllers.py [--repeat N] [--models DIR]

Cases, each timed N times alternating (best and median wall time, and the
real-time factor RTF = simulated time / best wall time):
- the paper scenario closed loop (robot, controller, reference; 10 s at
  1 ms) with either controller;
- the controller FMU alone in our master, constant inputs, 10 s at 1 ms.
Also prints how far the two closed loops are apart.
"""
from __future__ import annotations


import numpy as np
from timing import benchmark_args, alternate, print_table

from mgsta_cosim import study
from mgsta_cosim.cosim import Component, simulate

STOP, STEP = 10.0, 1e-3
INPUTS = {"q[1]": 0.1, "q[3]": 0.3, "qd[1]": 1.0, "qd[2]": 1.0, "dqd[1]": 0.5}


def main() -> None:
    args = benchmark_args(__doc__)
    runs = {}

    def closed_loop(controller):
        def run():
            runs[controller] = study.run(args.models, "paper", STOP, STEP, controller=controller)
        return run

    def alone(controller):
        fmu = args.models / study.CONTROLLER_FMUS[controller]
        return lambda: simulate([Component("controller", fmu, INPUTS)], [], STOP, STEP)

    cases = {f"closed loop, {c} controller": closed_loop(c) for c in ("native", "python")}
    cases.update({f"{c} controller FMU alone": alone(c) for c in ("native", "python")})
    times = alternate(cases, args.repeat)
    print(f"{STOP:g} s simulated at h = {STEP * 1e3:g} ms, {args.repeat} runs each")
    print_table(times, STOP, width=36)
    for kind in ("closed loop, {} controller", "{} controller FMU alone"):
        ratio = min(times[kind.format("python")]) / min(times[kind.format("native")])
        print(f"{kind.format('python')} / native wall time: {ratio:.2f}")
    native, python = runs["native"].data, runs["python"].data
    worst = max((float(np.max(np.abs(native[n] - python[n]))), n) for n in python.dtype.names[1:])
    print(f"closed loops apart by at most {worst[0]:.2e} ({worst[1]})")


if __name__ == "__main__":
    main()
