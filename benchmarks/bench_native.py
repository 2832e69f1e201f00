"""Benchmark of the native closed loop and the compiled step loop against
the strongest peers, side by side in one run.

    python benchmarks/bench_native.py [--repeat N] [--models DIR]

1. The all-native closed loop (ClosedLoopNative.ssp, paper set, 10 s at
   1 ms) end to end from the SSP file (unpack, load, initialize, run):
   our master (Gauss-Seidel, Jacobi) against ecos's Python API on the same
   SSP; and ours with the SSP opened once and the FMUs loaded once
   (FmuLibrary), the steady state of a campaign.
2. A generic SSP of the tests' small native C FMUs: a chain of sixteen
   (integrator -> fifteen gains with direct feedthrough, the last fed
   back; two FMU files), ours against ecos from the file: the fixed cost
   (a run of one step: unpack, load, instantiate, initialize) and 1 s and
   10 s at 1 ms end to end.
3. One native FMU (the native controller, constant inputs), per step: our
   master against FMPy's `simulate_fmu` (the difference of a 10 s and a
   1 s run, so that loading cancels out).
4. The all-native paper scenario through `simulate_system`: result in
   memory, and with the CSV written (the compiled float text, and Python's
   repr and loadtxt as before), from the file and opened + loaded; per step
   against the plain C loop of the same equations (benchmarks/plain_loop.c,
   the physical limit).
5. The pythonfmu closed loop (ClosedLoop.ssp, 10 s): the Python step loop
   (before) against the compiled one (after).

Runs alternate between the contenders; best and median of N are printed.
Goals: ours/ecos <= 1.0, then <= 0.5; one FMU <= 0.2 x FMPy; RTF >= 1000 in
memory, >= 0.5 x that with the CSV; a step <= 2.5 x the plain C loop.
"""
from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from timing import alternate, benchmark_args, best_median, timed

from mgsta_cosim.cosim import (Component, Connection, FmuLibrary, System, csv_files, open_ssp,
                               simulate, simulate_system, write_ssp)
from mgsta_cosim.fmus.toolchain import source_dir

TESTS = Path(__file__).resolve().parents[1] / "tests"
sys.path[:0] = [str(TESTS / "cosim"), str(TESTS / "fmus")]
from c_fmus import built_fmus  # noqa: E402  (the tests' C FMUs, built into a temporary folder)
from ecos_env import load_ecospy  # noqa: E402  (ecospy without system packages)

STOP, STEP = 10.0, 1e-3
N = round(STOP / STEP)
INPUTS = {"q[1]": 0.1, "q[3]": 0.3, "qd[1]": 1.0, "qd[2]": 1.0, "dqd[1]": 0.5}


def ecos_run(ssp: Path, parameter_set: str | None, stop: float = STOP) -> None:
    """ecos: load the SSP, initialize, the steps to `stop` natively in one call."""
    ecospy = load_ecospy()
    ecospy.EcosLib.set_log_level("warn")
    sim = ecospy.EcosSimulation(ssp_path=str(ssp), step_size=STEP)
    try:
        sim.init(parameter_set=parameter_set)
        sim.step(round(stop / STEP))
        sim.terminate()
    finally:
        sim.free()


def chain_ssp(folder: Path) -> Path:
    """integrator -> g1 -> ... -> g15 -> integrator (gains of direct feedthrough)."""
    fmus = built_fmus()
    gains = [f"g{i}" for i in range(1, 16)]
    comps = [Component("int", fmus["Integrator"])] + [Component(g, fmus["Gain"]) for g in gains]
    names = ["int.x"] + [f"{g}.y" for g in gains]
    links = [Connection(src, f"{g}.u") for src, g in zip(names, gains)]
    links.append(Connection(names[-1], "int.u"))
    values = {"int.x0": 1.0, **{f"{g}.k": 0.9 for g in gains}}
    return write_ssp(System("Chain", comps, links, {"base": values}, 0.0, STOP),
                     folder / "Chain.ssp")


def end_to_end(title: str, ssp: Path, parameter_set: str, repeat: int) -> None:
    """Case 1 or 2: ours and ecos from the file; ours steady (opened, loaded)."""
    library = FmuLibrary()
    with open_ssp(ssp) as system:
        cases = {
            "master GS, from the file": lambda: simulate_system(ssp, STOP, STEP,
                                                                parameter_set=parameter_set),
            "master Jacobi, from the file": lambda: simulate_system(
                ssp, STOP, STEP, algorithm="jacobi", parameter_set=parameter_set),
            "ecos (Python API), from the file": lambda: ecos_run(ssp, parameter_set),
            "master GS, opened + FmuLibrary": lambda: simulate_system(
                system, STOP, STEP, parameter_set=parameter_set, library=library),
        }
        times = alternate(cases, repeat)
    print(title)
    for name, samples in times.items():
        print(f"   {name:34s} {best_median(samples)}   {min(samples) / N * 1e6:7.2f} us/step")
    ecos = min(times["ecos (Python API), from the file"])
    for name in ("master GS, from the file", "master Jacobi, from the file",
                 "master GS, opened + FmuLibrary"):
        print(f"   {name} / ecos = {min(times[name]) / ecos:.2f} (goal <= 1.0, then <= 0.5)")


def chain_cost(ssp: Path, repeat: int) -> None:
    """Case 2: the chain from the file, ours (Gauss-Seidel) and ecos, one
    step (the fixed cost), 1 s and 10 s."""
    stops = {"one step": STEP, "1 s": 1.0, f"{STOP:g} s": STOP}
    cases = {}
    for label, stop in stops.items():
        cases[f"master, {label}"] = (lambda stop=stop: simulate_system(
            ssp, stop, STEP, parameter_set="base"))
        cases[f"ecos, {label}"] = lambda stop=stop: ecos_run(ssp, "base", stop)
    times = alternate(cases, repeat)
    print("2. chain of sixteen native test FMUs (Chain.ssp, two FMU files), from the file")
    for name, samples in times.items():
        print(f"   {name:34s} {best_median(samples)}")
    for label in stops:
        ratio = min(times[f"master, {label}"]) / min(times[f"ecos, {label}"])
        print(f"   {label:8s} master / ecos = {ratio:.2f} (goal <= 1.0)")


def single_fmu(fmu: Path, repeat: int) -> None:
    """Case 3: per-step time of one native FMU, ours against FMPy."""
    from fmpy import simulate_fmu

    def fmpy(stop):
        return simulate_fmu(str(fmu), stop_time=stop, step_size=STEP, output_interval=STEP,
                            fmi_type="CoSimulation", validate=False, start_values=INPUTS)

    def ours(stop):
        return simulate([Component("c", fmu, INPUTS)], [], stop, STEP)

    per_step = {"FMPy simulate_fmu": [], "master": []}
    for _ in range(repeat):
        for name, run in (("FMPy simulate_fmu", fmpy), ("master", ours)):
            per_step[name].append((timed(lambda: run(STOP)) - timed(lambda: run(1.0))) / (N - 1000))
    print(f"3. one native FMU ({fmu.name}, constant inputs), per step")
    for name, values in per_step.items():
        print(f"   {name:34s} {min(values) * 1e6:8.3f} us")
    ratio = min(per_step["master"]) / min(per_step["FMPy simulate_fmu"])
    print(f"   master / FMPy = {ratio:.3f} (goal <= 0.2)")


def plain_c_loop() -> float:
    """ns per step of benchmarks/plain_loop.c (compiled here, -O2, no FP contraction)."""
    native = source_dir() / "native"
    with tempfile.TemporaryDirectory() as tmp:
        exe = Path(tmp) / "plain_loop"
        subprocess.run(["gcc", "-O2", "-std=c99", "-ffp-contract=off", f"-I{native / 'mgsta'}",
                        f"-I{native / 'omnirobot'}", f"-I{native / 'core'}",
                        "-o", str(exe), str(Path(__file__).with_name("plain_loop.c")),
                        str(native / "mgsta" / "mgsta_model.c"),
                        str(native / "omnirobot" / "robot_model.c"), "-lm"],
                       check=True, capture_output=True, text=True)
        out = subprocess.run([str(exe), str(N), repr(STEP), "20"], check=True,
                             capture_output=True, text=True).stdout.split()
    return float(out[0])


def python_text(run):
    """`run` with the CSV written by Python's repr and read back by loadtxt (before #24)."""
    def before():
        fast = csv_files.format_rows, csv_files.parse_rows
        csv_files.format_rows = csv_files.parse_rows = lambda *args: None
        try:
            return run()
        finally:
            csv_files.format_rows, csv_files.parse_rows = fast
    return before


def paper_end_to_end(ssp: Path, repeat: int) -> None:
    """Case 4: the all-native paper scenario, in memory and with the CSV."""
    library = FmuLibrary()
    with tempfile.TemporaryDirectory() as tmp, open_ssp(ssp) as system:
        csv = Path(tmp) / "paper.csv"

        def from_file(**options):
            return lambda: simulate_system(ssp, STOP, STEP, parameter_set="paper", **options)

        def loaded(**options):
            return lambda: simulate_system(system, STOP, STEP, parameter_set="paper",
                                           library=library, **options)
        cases = {
            "in memory, from the file": from_file(),
            "with the CSV, from the file": from_file(output_file=csv),
            "the CSV by repr, from the file": python_text(from_file(output_file=csv)),
            "in memory, opened + FmuLibrary": loaded(),
            "with the CSV, opened + FmuLibrary": loaded(output_file=csv),
            "the CSV by repr, opened + library": python_text(loaded(output_file=csv)),
        }
        times = alternate(cases, repeat)

        def run(stop):
            return simulate_system(system, stop, STEP, parameter_set="paper", library=library)
        steps = [(timed(lambda: run(STOP)) - timed(lambda: run(1.0))) / (N - 1000)
                 for _ in range(repeat)]
    print(f"4. all-native paper scenario ({ssp.name}, {STOP:g} s), simulate_system")
    for name, samples in times.items():
        print(f"   {name:34s} {best_median(samples)}   RTF {STOP / min(samples):8.0f}")
    for where, memory, text, before in (
            ("from the file", "in memory, from the file", "with the CSV, from the file",
             "the CSV by repr, from the file"),
            ("opened + FmuLibrary", "in memory, opened + FmuLibrary",
             "with the CSV, opened + FmuLibrary", "the CSV by repr, opened + library")):
        print(f"   RTF with the CSV / in memory, {where}: {min(times[memory]) / min(times[text]):.2f}"
              f" (goal >= 0.5; by repr {min(times[memory]) / min(times[before]):.2f})")
    plain = plain_c_loop()
    print(f"   master per step (opened + loaded) {min(steps) * 1e9:8.0f} ns; plain C loop "
          f"{plain:6.0f} ns; ratio {min(steps) * 1e9 / plain:.1f} (goal <= 2.5)")
    print("   goals: RTF >= 1000 in memory, >= 0.5 x that with the CSV")


def pythonfmu_loop(ssp: Path, repeat: int) -> None:
    """Case 5: the pythonfmu closed loop, Python step loop against compiled."""
    with open_ssp(ssp) as system:
        cases = {f"{loop} step loop": (lambda loop=loop: simulate_system(
            system, STOP, STEP, parameter_set="paper", loop=loop)) for loop in ("python", "compiled")}
        times = alternate(cases, repeat)
    print(f"5. pythonfmu closed loop ({ssp.name}, {STOP:g} s)")
    for name, samples in times.items():
        print(f"   {name:34s} {best_median(samples)}   {min(samples) / N * 1e6:7.1f} us/step")
    print("   what is left is the pythonfmu FMUs' own Python")


def main() -> None:
    args = benchmark_args(__doc__)
    native_ssp = args.models / "ClosedLoopNative.ssp"
    print(f"{STOP:g} s at {STEP:g} s ({N} steps), {args.repeat} runs each")
    end_to_end("1. all-native closed loop (ClosedLoopNative.ssp)", native_ssp, "paper", args.repeat)
    with tempfile.TemporaryDirectory() as tmp:
        chain_cost(chain_ssp(Path(tmp)), args.repeat)
    single_fmu(args.models / "MGSTAControllerNative.fmu", args.repeat)
    paper_end_to_end(native_ssp, args.repeat)
    pythonfmu_loop(args.models / "ClosedLoop.ssp", max(1, args.repeat // 2))


if __name__ == "__main__":
    main()
