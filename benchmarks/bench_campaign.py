"""Benchmark of campaigns against their ideal: N runs on W workers cost N x (one run) / W.

    python benchmarks/bench_campaign.py [--runs N] [--repeat R] [--cases 1,2,3,4,5] [--models DIR]

The spec is `campaigns/robustness.toml` (all native, 10 s at 1 ms); every
case but 5 on 2 workers. Wall times and CPU times (this process and the
processes it waited for: resource.getrusage), so that the overhead shows
even on a machine shared with other work.

1. The ideal and the in-memory campaign: t1, one in-process run of the
   spec's run 0 (opened once, FmuLibrary, compiled loop, recording only
   the metrics' columns, runner.RECORD), and t1 with its metrics and
   envelope (runner.execute_run); `campaign(spec, N, workers=2)` in
   memory. Efficiency = N t1 / 2 / wall (goal >= 0.85), and its CPU
   counterpart N t1_cpu / (CPU of the campaign, workers included). The
   cases alternate, best of --repeat (default 3; t1 best of 5 a round).
   And what the machine's two cores give: execute_run repeated in one
   worker process alone, then in two at once (alternated): capacity C =
   2 x (runs a second of the pair) / (runs a second alone), at most 2; the
   campaign's efficiency against the ideal the machine allows, N t1 / C.
2. The CLI: `mgsta-cosim campaign ... --runs N --workers 2 --out DIR` in a
   fresh interpreter, alternated with the in-memory campaign; its fixed
   cost (imports, spec checks, runs.csv and envelope.csv, figures, the
   worst run's re-run) = CLI wall - in-memory wall (goal <= 3 s); and
   `mgsta-cosim --version`.
3. Dask: `campaign(..., scheduler="local-dask")` (its cluster started
   and closed inside) against local processes, alternated (goal <= 1.2x).
4. Parallel efficiency on the machine: N/2 runs on 1 worker and on 2.
5. The pythonfmu FMUs (fmus = "python"): 8 runs on the cores, runs per minute.
"""
from __future__ import annotations

import argparse
import concurrent.futures as futures
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from timing import timed

from mgsta_cosim import study
from mgsta_cosim.campaign import campaign, load_spec, sampled_values
from mgsta_cosim.campaign import runner
from mgsta_cosim.campaign.runner import Closed, RECORD, Job, default_workers, execute_run
from mgsta_cosim.cosim import FmuLibrary, simulate_system, write_ssp

ROOT = Path(__file__).resolve().parents[1]
WORKERS = 2


def cpu() -> float:
    """CPU seconds (user + system) of this process and of the processes it has waited for."""
    own, children = (resource.getrusage(w) for w in (resource.RUSAGE_SELF,
                                                       resource.RUSAGE_CHILDREN))
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def measured(fn) -> tuple[float, float]:
    """(wall s, CPU s) of one call of `fn`."""
    wall, used = time.perf_counter(), cpu()
    fn()
    return time.perf_counter() - wall, cpu() - used


def rounds(cases: dict, repeat: int) -> dict:
    """name -> the (wall, CPU) of the round of least wall time of each of
    `cases` (name -> call), the cases alternating within a round."""
    found = {name: [] for name in cases}
    for _ in range(repeat):
        for name, fn in cases.items():
            found[name].append(measured(fn))
    return {name: min(samples) for name, samples in found.items()}


def one_run(spec, models: Path, folder: Path):
    """(run, run with metrics, closed loop, job): calls doing run 0 of `spec`
    in this process, as a worker does it (the closed loop opened once, an
    FmuLibrary), and the Closed and Job of that run."""
    spec = replace(spec, fmus=spec.fmus or study.default_fmus(models))
    loop = study.system(models, spec.controller, spec.plant, spec.fmus)
    nominal = {**loop.parameter_sets[spec.scenario], **spec.start_values}
    values = {**spec.start_values, **{k: v for k, v in sampled_values(spec, nominal, 1)[0].items()
                                      if k in spec.parameters}}
    closed = Closed(write_ssp(loop, folder / "closed_loop.ssp").read_bytes())
    library = FmuLibrary()
    job = Job(0, values, spec.scenario, spec.stop_time, spec.step)

    def run():
        simulate_system(loop, spec.stop_time, spec.step, parameter_set=spec.scenario,
                        start_values=values, record=RECORD, library=library)

    def with_metrics():
        assert execute_run(closed, job).status != "failed"

    run(), with_metrics()  # warm: FMUs loaded, the compiled loop built
    return run, with_metrics, closed, job


def _repeated(job: Job, count: int) -> float:
    """In a worker process: the wall time (s) of `count` execute_run of `job`
    on the closed loop the worker was started with."""
    start = time.perf_counter()
    for _ in range(count):
        execute_run(runner._SHIPPED[0], job)
    return time.perf_counter() - start


def capacity(closed: Closed, job: Job, repeat: int, count: int = 40) -> float:
    """The runs a second two worker processes at once give over one alone's
    (at most 2): `count` runs each, alternated, the best of `repeat` rounds."""
    with futures.ProcessPoolExecutor(2, initializer=runner._worker_start,
                                     initargs=(os.getpid(), closed)) as pool:
        list(pool.map(_repeated, [job, job], [2, 2]))  # warm both
        alone, pair = [], []
        for _ in range(repeat):
            alone.append(pool.submit(_repeated, job, count).result())
            start = time.perf_counter()
            list(pool.map(_repeated, [job, job], [count, count]))
            pair.append(time.perf_counter() - start)
    return 2 * min(alone) / min(pair)


def best_of(fn, count: int) -> tuple[float, float]:
    """The least (wall, CPU) of `count` calls of `fn`."""
    return min(measured(fn) for _ in range(count))


def ideal(spec, models: Path, n: int, repeat: int, tmp: Path) -> float:
    """Case 1; returns the in-memory campaign's wall time (s)."""
    run, with_metrics, closed, job = one_run(spec, models, tmp)
    singles = {"run": [], "metrics": []}

    def single():
        singles["run"].append(best_of(run, 5))
        singles["metrics"].append(best_of(with_metrics, 5))

    found = rounds({"single": single,
                    "memory": lambda: campaign(spec, n, WORKERS, models=models)}, repeat)
    (t1, c1), (tm, _) = min(singles["run"]), min(singles["metrics"])
    wall, used = found["memory"]
    print(f"1. one in-process run (10 s at 1 ms, RECORD only): {1e3 * t1:.1f} ms wall, "
          f"{1e3 * c1:.1f} ms CPU; with its metrics and envelope (execute_run) {1e3 * tm:.1f} ms")
    print(f"   campaign({n} runs, workers={WORKERS}) in memory: {wall:.2f} s wall, {used:.2f} s "
          f"CPU (ideal {n * t1 / WORKERS:.2f} s wall, {n * c1:.2f} s CPU)")
    print(f"   efficiency N t1 / W / wall = {n * t1 / WORKERS / wall:.2f} (goal >= 0.85); "
          f"CPU efficiency N t1_cpu / CPU = {n * c1 / used:.2f}; "
          f"per run {1e3 * (used - n * c1) / n:+.2f} ms CPU over t1")
    c = capacity(closed, job, repeat)
    print(f"   the machine: two workers at once give {c:.2f} x the runs a second of one "
          f"(execute_run; 2 at best); efficiency against the ideal it allows, "
          f"N t1 / C / wall = {n * t1 / c / wall:.2f}")
    return wall


def cli(spec_path: Path, models: Path, n: int, repeat: int, tmp: Path) -> None:
    """Case 2: the CLI against the in-memory campaign, and --version."""
    spec = load_spec(spec_path)
    count = iter(range(10 ** 6))

    def command():
        out = tmp / f"cli{next(count)}"
        subprocess.run([sys.executable, "-m", "mgsta_cosim.cli", "campaign", str(spec_path),
                        "--runs", str(n), "--workers", str(WORKERS), "--models", str(models),
                        "--out", str(out)], check=True, stdout=subprocess.DEVNULL)

    def written():
        campaign(spec, n, WORKERS, out=tmp / f"written{next(count)}", models=models)

    found = rounds({"cli": command, "written": written,
                    "memory": lambda: campaign(spec, n, WORKERS, models=models)}, repeat)
    (tc, cc), (tw, cw), (tm, cm) = found["cli"], found["written"], found["memory"]
    version = min(timed(lambda: subprocess.run([sys.executable, "-m", "mgsta_cosim.cli",
                                                "--version"], check=True,
                                               stdout=subprocess.DEVNULL)) for _ in range(5))
    print(f"2. `mgsta-cosim campaign --runs {n} --workers {WORKERS}`: {tc:.2f} s wall "
          f"({cc:.2f} s CPU); in memory {tm:.2f} s ({cm:.2f} s CPU); fixed cost "
          f"{tc - tm:.2f} s wall (goal <= 3 s)")
    print(f"   of which results written in-process (runs.csv, envelope.csv, summary, figures, "
          f"the worst re-run): {tw - tm:.2f} s wall ({cw - cm:.2f} s CPU); the rest (imports, "
          f"start): {tc - tw:.2f} s; `mgsta-cosim --version` {version:.2f} s")


def dask(spec, models: Path, n: int, repeat: int) -> None:
    """Case 3: local-dask (cluster start included) against local processes."""
    found = rounds({"dask": lambda: campaign(spec, n, WORKERS, scheduler="local-dask",
                                             models=models),
                    "local": lambda: campaign(spec, n, WORKERS, models=models)}, repeat)
    (td, cd), (tl, cl) = found["dask"], found["local"]
    print(f"3. {n} runs on local-dask ({WORKERS} workers, the cluster's start and close "
          f"included): {td:.2f} s wall ({cd:.2f} s CPU), local processes {tl:.2f} s "
          f"({cl:.2f} s CPU): {td / tl:.2f}x (goal <= 1.2x)")


def scaling(spec, models: Path, n: int, repeat: int) -> None:
    """Case 4: n runs on 1 worker and on 2."""
    found = rounds({1: lambda: campaign(spec, n, 1, models=models),
                    2: lambda: campaign(spec, n, 2, models=models)}, repeat)
    (t1, _), (t2, _) = found[1], found[2]
    print(f"4. {n} runs: 1 worker {t1:.2f} s, 2 workers {t2:.2f} s, "
          f"parallel efficiency {t1 / (2 * t2):.2f}")


def python_fmus(spec, models: Path, runs: int = 8) -> None:
    """Case 5: the pythonfmu FMUs on the cores."""
    cores = default_workers()
    tp = timed(lambda: campaign(replace(spec, fmus="python"), runs, cores, models=models))
    print(f"5. pythonfmu FMUs: {runs} runs on {cores} workers in {tp:.1f} s: "
          f"{60 * runs / tp:.1f} runs per minute")


def main() -> None:
    """Run the chosen cases and print their figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--repeat", type=int, default=3, help="best of N (default 3)")
    ap.add_argument("--cases", default="1,2,3,4,5", help="which cases (default all)")
    ap.add_argument("--models", type=Path, default=Path("models"))
    ap.add_argument("--spec", type=Path, default=ROOT / "campaigns" / "robustness.toml")
    args = ap.parse_args()
    study.build_models(args.models, force=False, log=lambda *_: None)
    spec = load_spec(args.spec)
    cases = {int(c) for c in args.cases.split(",")}
    n = args.runs
    with tempfile.TemporaryDirectory() as folder:
        tmp = Path(folder)
        if 1 in cases:
            ideal(spec, args.models, n, args.repeat, tmp)
        if 2 in cases:
            cli(args.spec, args.models, n, args.repeat, tmp)
    if 3 in cases:
        dask(spec, args.models, n, args.repeat)
    if 4 in cases:
        scaling(spec, args.models, max(n // 2, 4), args.repeat)
    if 5 in cases:
        python_fmus(spec, args.models)


if __name__ == "__main__":
    main()
