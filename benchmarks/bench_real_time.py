"""Benchmark of real-time pacing: how well a paced run keeps to the wall clock.

    python benchmarks/bench_real_time.py [--factor F] [--stop-time T] [--models DIR]

The all-native paper scenario (ClosedLoopNative.ssp, 1 ms) paced at F
simulated seconds per wall second (default 1: real time, 10 s): the wall
time of the run against T / F, and the report of the pacer (the points
late, the lateness at release at its percentiles: the jitter a
hardware-in-the-loop user checks). Then the same run unpaced, for its
slack: how much of each 1 ms step the loop leaves free.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from mgsta_cosim.cosim import simulate_system
from mgsta_cosim.study import build_models


def main() -> None:
    """Run the paced scenario and print its figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--factor", type=float, default=1.0)
    p.add_argument("--stop-time", type=float, default=10.0)
    p.add_argument("--models", type=Path, default=Path("models"))
    args = p.parse_args()
    build_models(args.models, force=False)
    ssp = args.models / "ClosedLoopNative.ssp"
    reports = []
    start = time.perf_counter()
    simulate_system(ssp, args.stop_time, 1e-3, parameter_set="paper", record=["robot.q[1]"],
                    real_time=args.factor, on_pacing=reports.append)
    wall = time.perf_counter() - start
    start = time.perf_counter()
    simulate_system(ssp, args.stop_time, 1e-3, parameter_set="paper", record=["robot.q[1]"])
    unpaced = time.perf_counter() - start
    r = reports[0]
    target = args.stop_time / args.factor
    ms = {k: 1e3 * v for k, v in r.items() if k.endswith("_s")}
    print(f"paced x{args.factor:g}: {args.stop_time:g} s simulated in {wall:.3f} s wall end to "
          f"end (target {target:.3f} s, {wall - target:+.3f} s: unpacking, loading, "
          f"initialization); stepping {ms['wall_time_s'] / 1e3:.3f} s")
    print(f"points {r['points']}, late {r['late_points']} "
          f"({100 * r['late_points'] / max(r['points'], 1):.2f} %), smallest slack "
          f"{ms['min_slack_s']:.3f} ms")
    print(f"lateness at release: p50 {ms['lateness_p50_s']:.3f} ms, p90 "
          f"{ms['lateness_p90_s']:.3f} ms, p99 {ms['lateness_p99_s']:.3f} ms, max "
          f"{ms['lateness_max_s']:.3f} ms")
    print(f"unpaced, the same run: {unpaced:.3f} s end to end "
          f"({unpaced / args.stop_time * 1e6 / 1e3:.1f} us of work per 1 ms step on average)")


if __name__ == "__main__":
    main()
