"""Benchmark of `mgsta-cosim campaign` on the shipped robustness spec.

    python benchmarks/bench_campaign.py [--runs N] [--python-runs M] [--models DIR]

1. `campaigns/robustness.toml` (all native, 10 s at 1 ms): N runs
   (default 1000) on local processes with workers = the cores; goal under
   60 s wall on a 2-core machine, then under 20 s.
2. Parallel efficiency: N/2 runs on 1 worker and on 2 (t1 / (2 t2)).
3. The Dask scheduler against local processes: the same N/2 runs on a
   LocalCluster of 2 workers (cluster start included and apart), the
   overhead per run ((t_dask - t_local) / runs). Cases 2 and 3: best of
   --repeat (default 2), the contenders alternating.
4. The pythonfmu FMUs (fmus = "python"): M runs (default 8) on the cores,
   runs per minute.

Each case writes into its own temporary folder; wall times exclude
nothing but the FMU build (done before). The campaigns are in memory
except case 1 (which writes runs.csv, the figures and worst/ as the CLI).
"""
from __future__ import annotations

import argparse
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from distributed import Client, LocalCluster

from timing import alternate, timed

from mgsta_cosim import study
from mgsta_cosim.campaign import campaign, load_spec
from mgsta_cosim.campaign.runner import default_workers

ROOT = Path(__file__).resolve().parents[1]


def best(cases: dict, repeat: int) -> dict:
    """The best wall time (s) of each of `cases` (name -> call) over
    `repeat` rounds, the cases alternating within a round."""
    return {name: min(found) for name, found in alternate(cases, repeat).items()}


def main() -> None:
    """Run the four cases and print their figures."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--python-runs", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=2, help="best of N for cases 2 and 3")
    ap.add_argument("--models", type=Path, default=Path("models"))
    ap.add_argument("--spec", type=Path, default=ROOT / "campaigns" / "robustness.toml")
    args = ap.parse_args()
    study.build_models(args.models, force=False, log=lambda *_: None)
    spec = load_spec(args.spec)
    cores = default_workers()
    n, small = args.runs, max(args.runs // 2, 4)
    with tempfile.TemporaryDirectory() as tmp:
        t = timed(lambda: campaign(spec, n, cores, out=Path(tmp) / "c", models=args.models))
        print(f"1. {n} runs of {spec.stop_time:g} s at {spec.step:g} s, native, {cores} workers, "
              f"results written: {t:.1f} s wall ({1000 * t / n:.1f} ms a run)")
    t1, t2 = best({1: lambda: campaign(spec, small, 1, models=args.models),
                   2: lambda: campaign(spec, small, 2, models=args.models)}, args.repeat).values()
    print(f"2. {small} runs (best of {args.repeat}): 1 worker {t1:.2f} s, 2 workers {t2:.2f} s, "
          f"parallel efficiency {t1 / (2 * t2):.2f}")
    start = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None)
    started = time.perf_counter() - start
    client = Client(cluster)
    td, t2 = best({"dask": lambda: campaign(spec, small, 2, scheduler=cluster.scheduler_address,
                                            models=args.models),
                   "local": lambda: campaign(spec, small, 2, models=args.models)},
                  args.repeat).values()
    client.close()
    cluster.close()
    print(f"3. {small} runs on Dask (2 workers, a LocalCluster started apart in {started:.1f} s): "
          f"{td:.2f} s, local processes {t2:.2f} s: overhead {1000 * (td - t2) / small:.2f} ms a run")
    python = replace(spec, fmus="python")
    tp = timed(lambda: campaign(python, args.python_runs, cores, models=args.models))
    print(f"4. pythonfmu FMUs: {args.python_runs} runs on {cores} workers in {tp:.1f} s: "
          f"{60 * args.python_runs / tp:.1f} runs per minute")


if __name__ == "__main__":
    main()
