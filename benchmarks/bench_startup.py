"""Benchmark of the command line's start: the wall time of `mgsta-cosim
--version`, `--help` and `run --help` through the installed entry point.

    python benchmarks/bench_startup.py [--repeat N]

Each case starts a fresh process, --repeat times (default 10), the cases
alternating; prints the best and median wall time of each. Goal: each
under 0.3 s. `python -X importtime -c "import mgsta_cosim.cli"` tells
which imports cost the rest.
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

from timing import alternate, best_median

CASES = (["--version"], ["--help"], ["run", "--help"])
"""The command lines timed (after `mgsta-cosim`)."""


def entry_point() -> str:
    """The `mgsta-cosim` script beside this interpreter, else on PATH."""
    beside = Path(sys.executable).with_name("mgsta-cosim")
    found = str(beside) if beside.is_file() else shutil.which("mgsta-cosim")
    if found is None:
        sys.exit("mgsta-cosim is not installed (pip install -e .)")
    return found


def main() -> None:
    """Time the CASES and print one best/median line each."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10, help="starts per case (default 10)")
    args = ap.parse_args()
    script = entry_point()
    cases = {" ".join(argv): (lambda argv=argv: subprocess.run(
        [script, *argv], stdout=subprocess.DEVNULL, check=True)) for argv in CASES}
    for name, times in alternate(cases, args.repeat).items():
        print(f"mgsta-cosim {name:<12}{best_median(times, 3)}")


if __name__ == "__main__":
    main()
