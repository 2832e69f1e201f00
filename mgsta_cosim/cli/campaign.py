"""`mgsta-cosim campaign`: robustness over sampled plants, or any SSP
system over sampled start values with its own metrics."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .. import campaign as campaigns
from .argtypes import whole
from .common import add_results_option
from .progress import progress_bar

__all__ = ["add_parallel_options", "cmd_campaign", "register", "run_count"]


def cmd_campaign(args) -> int:
    """`campaign SPEC.toml` with parsed `args`: the runs into --out (default:
    the spec's `name`, else its file name without .toml), rows kept as they
    finish; prints the summary."""
    spec = campaigns.load_spec(args.spec)
    out = Path(args.out) if args.out else Path(spec.name or Path(args.spec).stem)
    update, close = progress_bar(args.runs or spec.runs)
    try:
        rows = campaigns.campaign(spec, args.runs, args.workers, args.scheduler, out,
                                  args.resume, update, args.models, args.certify,
                                  "parquet" in args.results)
    except KeyboardInterrupt:
        close()
        if (out / campaigns.results.RUNS).is_file():
            print(f"campaign: interrupted; the finished runs are in {out / campaigns.results.RUNS}: "
                  f"the same command with --resume continues it", file=sys.stderr)
        raise
    finally:
        close()
    passed = sum(row["pass"] for row in rows)
    failed = sum(row["status"] in campaigns.BAD for row in rows)
    parquet = f", {campaigns.results.RUNS_PARQUET}" if "parquet" in args.results else ""
    if spec.system is not None:
        print(f"wrote {out / 'runs.csv'} ({len(rows)} runs, {passed} passed, {failed} failed)"
              f"{parquet}, summary.txt and histograms.png")
    else:
        print(f"wrote {out / 'runs.csv'} ({len(rows)} runs, {passed} passed, "
              f"{failed} failed or diverged){parquet}, summary.txt, figures and {campaigns.WORST}/")
    print((out / "summary.txt").read_text(), end="")
    if args.certify:
        counts = {v: sum(row["verdict"] == v for row in rows)
                  for v in ("certified", "not certified", "falsified")}
        best = max((row["certificate"] for row in rows), default=float("nan"))
        print("Theorem 1 (columns certificate, verdict): " + ", ".join(
            f"{n} {v}" for v, n in counts.items()) + f"; largest (eq:FeasibCond) margin {best:.4g}")
    return 0


def run_count(text: str) -> int:
    """`text` as a number of runs: a whole number from 1 to MAX_RUNS."""
    count = whole(text)
    if count > campaigns.MAX_RUNS:
        raise argparse.ArgumentTypeError(f"'{text}' runs are more than the most a campaign runs "
                                         f"({campaigns.MAX_RUNS:.0e})")
    return count


def _scheduler(text: str) -> str:
    """`local-dask` or a Dask scheduler address (tcp://host:port, tls://...)."""
    if text == "local-dask" or ("://" in text and text.rpartition(":")[2].isdigit()):
        return text
    raise argparse.ArgumentTypeError(f"'{text}' is neither local-dask nor an address such as "
                                     f"tcp://host:8786")


def add_parallel_options(p: argparse.ArgumentParser) -> None:
    """Add --workers and --scheduler, where a campaign's runs go (campaign, tune).

    Parameters
    ----------
    p : the command's parser
    """
    p.add_argument("--workers", type=whole, default=None,
                   help="parallel runs (default: the cores; never more than the runs)")
    p.add_argument("--scheduler", type=_scheduler, default=None, metavar="ADDRESS|local-dask",
                   help="run on Dask: a scheduler address (tcp://host:port) or local-dask "
                        "(a LocalCluster started here) (default: local processes)")


def register(sub) -> argparse.ArgumentParser:
    """Add the `campaign` subcommand to subparsers `sub`; returns its parser."""
    about = ("campaign: the closed loop over sampled plants, or any SSP system (a spec's "
             "system) over sampled start values with its own metrics")
    c = sub.add_parser("campaign", help=about, description=about)
    c.add_argument("spec", metavar="SPEC",
                   help="campaign spec (TOML), e.g. campaigns/robustness.toml, "
                        "campaigns/closed_loop_metrics.toml")
    c.add_argument("--runs", type=run_count, default=None,
                   help="number of runs (default: the spec's; at most 1e7)")
    add_parallel_options(c)
    c.add_argument("--out", default=None, help="results folder (default: the spec's name setting, else its file name "
                        "without .toml)")
    c.add_argument("--resume", action="store_true",
                   help="skip the runs already in the --out folder's runs.csv")
    c.add_argument("--models", type=Path, default=Path("models"),
                   help="FMU folder, built there if missing or built from other sources (default: models)")
    c.add_argument("--certify", action="store_true",
                   help="add each plant's Theorem-1 certificate, the (eq:FeasibCond) margin, and "
                        "its verdict (certified, not certified, falsified) to runs.csv as the "
                        "columns certificate and verdict (default: off)")
    add_results_option(c, ("csv", "parquet"),
                       what=" (runs.csv is always written; parquet adds runs.parquet, written "
                            "at the end, needs pyarrow)")
    c.set_defaults(func=cmd_campaign)

    return c
