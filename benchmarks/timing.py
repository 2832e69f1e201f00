"""Timing helpers shared by the benchmark scripts (not a test)."""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Callable

from mgsta_cosim import study


def benchmark_args(doc: str) -> argparse.Namespace:
    """Parse --repeat N and --models DIR, and build the FMUs there if missing."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs per case (default 3)")
    ap.add_argument("--models", type=Path, default=Path("models"), help="FMU folder")
    args = ap.parse_args()
    study.build_models(args.models, force=False, log=lambda *_: None)
    return args


def timed(fn: Callable[[], object]) -> float:
    """Wall time (s) of one call."""
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def alternate(cases: dict[str, Callable[[], object]], repeat: int) -> dict[str, list[float]]:
    """Time every case `repeat` times, cycling through the cases so that
    machine load affects them alike; returns the wall times per case."""
    times: dict[str, list[float]] = {name: [] for name in cases}
    for _ in range(repeat):
        for name, fn in cases.items():
            times[name].append(timed(fn))
    return times


def best_median(samples: list[float], digits: int = 4) -> str:
    """"best ... s   median ... s" of wall times `samples` (s), `digits` decimals."""
    return (f"best {min(samples):8.{digits}f} s   "
            f"median {statistics.median(samples):8.{digits}f} s")


def print_table(times: dict[str, list[float]], simulated: float, width: int = 38) -> None:
    """Best and median wall time and the real-time factor of the best."""
    print(f"{'case':<{width}}{'best (s)':>10}{'median (s)':>12}{'RTF (best)':>12}")
    for name, t in times.items():
        print(f"{name:<{width}}{min(t):>10.3f}{statistics.median(t):>12.3f}"
              f"{simulated / min(t):>12.2f}")
