"""Benchmark of the co-simulation master, side by side in one run.

    python benchmarks/bench_master.py [--repeat N] [--models DIR]

1. The paper scenario (ClosedLoop.ssp, 10 s at 1 ms) through the master in
   Gauss-Seidel and Jacobi mode and through ecos's Python API (the same
   SSP and FMUs, stepped natively in one call, nothing read back).
2. One native FMU (the native MGSTA controller, constant inputs): FMPy's
   own `simulate_fmu` loop against the master, per step (the difference of
   a 10 s and a 1 s run, so that loading and instantiation cancel out).
3. The master's step split into the FMUs' own work and the master's
   overhead, two ways: against the same FMU calls (doStep, batched get/set)
   replayed in a bare loop without the master's bookkeeping, and by a timer
   around every fmi2 call of a master run (the time outside the calls).

Runs alternate between the contenders; best and median of N are printed.
Goals: master <= 1.5x ecos; single-FMU step <= FMPy's; overhead < 25 %.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from timing import alternate, benchmark_args, best_median, timed

from mgsta_cosim import study
from mgsta_cosim.cosim import Component, GaussSeidel, open_ssp, simulate, simulate_system
from mgsta_cosim.cosim.coupling import Coupling
from mgsta_cosim.cosim.instance import FmuInstance, release, shared_callbacks
from mgsta_cosim.cosim.system import with_start_values

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "fmus"))
from ecos_env import load_ecospy  # noqa: E402  (the tests' helper: ecospy without system packages)

STOP, STEP = 10.0, 1e-3


def ecos_paper(ssp: Path) -> None:
    ecospy = load_ecospy()
    EcosLib, EcosSimulation = ecospy.EcosLib, ecospy.EcosSimulation

    EcosLib.set_log_level("warn")
    sim = EcosSimulation(ssp_path=str(ssp), step_size=STEP)
    try:
        sim.init(parameter_set="paper")
        sim.step(round(STOP / STEP))
        sim.terminate()
    finally:
        sim.free()


def fmpy_single(fmu: Path, stop: float):
    from fmpy import simulate_fmu

    return simulate_fmu(str(fmu), stop_time=stop, step_size=STEP, output_interval=STEP,
                        fmi_type="CoSimulation", validate=False)


def master_single(fmu: Path, stop: float, outputs: list[str]):
    return simulate([Component("c", fmu)], [], stop, STEP,
                           record=[f"c.{name}" for name in outputs])


def paper_cases(ssp: Path, repeat: int) -> dict[str, list[float]]:
    cases = {
        "master, Gauss-Seidel": lambda: simulate_system(ssp, STOP, STEP, parameter_set="paper"),
        "master, Jacobi": lambda: simulate_system(ssp, STOP, STEP, algorithm="jacobi",
                                                  parameter_set="paper"),
        "ecos (Python API)": lambda: ecos_paper(ssp),
    }
    return alternate(cases, repeat)


def single_cases(fmu: Path, repeat: int) -> dict[str, float]:
    from fmpy import read_model_description

    outputs = [v.name for v in read_model_description(str(fmu)).modelVariables
               if v.causality == "output"]
    per_step = {"FMPy simulate_fmu": [], "master": []}
    runs = {"FMPy simulate_fmu": lambda stop: fmpy_single(fmu, stop),
            "master": lambda stop: master_single(fmu, stop, outputs)}
    long_steps = round(STOP / STEP) - round(1.0 / STEP)
    for _ in range(repeat):
        for name, run in runs.items():
            per_step[name].append((timed(lambda: run(STOP)) - timed(lambda: run(1.0))) / long_steps)
    return {name: min(values) for name, values in per_step.items()}


class _Timed:
    """A raw fmi2 function with the time spent inside it summed up."""

    total = 0.0

    def __init__(self, func):
        self.func = func
        self.argtypes = getattr(func, "argtypes", None)

    def __call__(self, *args):
        start = time.perf_counter()
        status = self.func(*args)
        _Timed.total += time.perf_counter() - start
        return status


def overhead_split(models: Path, repeat: int, steps: int = 3000) -> dict[str, float]:
    """Per-step times (s, best of `repeat`, alternating; each the difference
    of a run of `steps` and one of steps/5, so loading and instantiation
    cancel out): the master (Gauss-Seidel, no output file); the same master
    with a timer around every fmi2 call, and the time inside those calls (the
    timer's own cost counts as the master's); a bare replay of the same FMU
    calls without the master's bookkeeping. The master runs its Python step
    loop here (the compiled one is timed by bench_loop.py and bench_native.py:
    it calls the FMUs' functions from C, where no Python timer can sit)."""
    closed_loop = study.system(models)
    comps = with_start_values(closed_loop, "paper")
    short = steps // 5

    def per_step(measure) -> float:
        return (measure(steps) - measure(short)) / (steps - short)

    def master_run(n: int) -> float:
        return timed(lambda: simulate(comps, closed_loop.connections, n * STEP, STEP,
                                      loop="python"))

    def timed_master_run(n: int) -> float:
        raw = FmuInstance.raw
        FmuInstance.raw = lambda self, function: _Timed(raw(self, function))
        try:
            _Timed.total = 0.0
            wall = master_run(n)
        finally:
            FmuInstance.raw = raw
        timed_master_run.inside[n] = _Timed.total
        return wall
    timed_master_run.inside = {}

    def bare_run(n: int) -> float:
        return _replay(comps, closed_loop.connections, n)

    samples = {"master step": [], "master step, every fmi2 call timed": [],
               "inside the fmi2 calls": [], "bare replay of the FMU calls": []}
    for _ in range(repeat):
        samples["master step"].append(per_step(master_run))
        samples["master step, every fmi2 call timed"].append(per_step(timed_master_run))
        inside = timed_master_run.inside
        samples["inside the fmi2 calls"].append((inside[steps] - inside[short]) / (steps - short))
        samples["bare replay of the FMU calls"].append(per_step(bare_run))
    return {name: min(values) for name, values in samples.items()}


def _replay(comps, connections, steps: int) -> float:
    """Wall time of the master's FMU calls for `steps` steps, replayed in a
    bare loop (same batches and buffers, no copying, checks or records)."""
    instances = {c.name: FmuInstance(c.name, c.fmu) for c in comps}
    start = time.perf_counter()
    try:
        callbacks = shared_callbacks(instances)
        for inst in instances.values():
            inst.instantiate(callbacks)
            inst.call("fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0)
            inst.call("fmi2EnterInitializationMode")
            inst.call("fmi2ExitInitializationMode")
        run = Coupling(instances, comps, connections, GaussSeidel(), None, None, True,
                       np.arange(steps + 1) * STEP)
        run.make_transfers()
        plan = [(op.func, op.component, op.vr, op.n, op.buffer) for op in run.ops]
        steppers = [(inst.raw("fmi2DoStep"), inst.fmu.component) for inst in instances.values()]
        for f, c, vr, n, buf in plan:
            f(c, vr, n, buf)
        for k in range(steps):
            for f, c in steppers:
                f(c, k * STEP, STEP, 1)
            for f, c, vr, n, buf in plan:
                f(c, vr, n, buf)
    finally:
        for inst in instances.values():
            inst.free()
        release(instances)
    return time.perf_counter() - start


def main() -> None:
    args = benchmark_args(__doc__)
    ssp = args.models / "ClosedLoop.ssp"
    with open_ssp(ssp):
        pass  # fail early on a broken SSP

    print(f"1. paper scenario, {STOP:g} s at {STEP:g} s ({round(STOP / STEP)} steps), "
          f"{args.repeat} runs each")
    times = paper_cases(ssp, args.repeat)
    for name, samples in times.items():
        print(f"   {name:24s} {best_median(samples, 3)}")
    ecos = min(times["ecos (Python API)"])
    for name in ("master, Gauss-Seidel", "master, Jacobi"):
        print(f"   {name} / ecos = {min(times[name]) / ecos:.2f} (goal <= 1.5)")

    native = args.models / "MGSTAControllerNative.fmu"
    print(f"2. one native FMU ({native.name}, constant inputs), per step")
    single = single_cases(native, args.repeat)
    for name, value in single.items():
        print(f"   {name:24s} {value * 1e6:8.2f} us")
    print(f"   master / FMPy = {single['master'] / single['FMPy simulate_fmu']:.2f} (goal <= 1)")

    print("3. the master's paper-scenario step split (Gauss-Seidel), per step")
    split = overhead_split(args.models, args.repeat)
    for name, value in split.items():
        print(f"   {name:36s} {value * 1e6:8.1f} us")
    bare = split["master step"] - split["bare replay of the FMU calls"]
    timed_out = 1 - split["inside the fmi2 calls"] / split["master step, every fmi2 call timed"]
    print(f"   master's own overhead: {bare * 1e6:.1f} us = {100 * bare / split['master step']:.1f} % "
          f"of a step against the bare replay; {100 * timed_out:.1f} % outside the fmi2 calls "
          f"in the timed run (timer cost included) (goal < 25 %)")

if __name__ == "__main__":
    main()
