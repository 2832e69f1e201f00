"""The record of a run, `<name>.json` beside its CSV: what ran (the command
line, the scenario and every override, stop time, step, algorithm, the FMUs
with their SHA-256, GUID and the digest of the sources they were built from,
the package versions), how it ended (status,
metrics) and when (start time in UTC, wall time).

Pure functions but `fmus_used` and `package_versions`, which read the FMU
files and the installed packages; `write_record` writes the JSON.
"""
from __future__ import annotations

import json
import math
import platform
import shlex
from datetime import datetime
from importlib import metadata
from pathlib import Path

from ..cosim.fingerprint import fmu_fingerprint
from ..fmus.stamp import built_from
from .closed_loop import FMU_FILES
from .run_config import Override, RunSettings
from .runner import PAPER_STEP
from .verdict import Verdict

__all__ = ["FORMAT", "PACKAGES", "STOPPED", "COMPLETE", "describe", "command_line",
           "fmus_used", "package_versions", "run_status", "json_metrics", "run_record",
           "write_record", "record_title"]

_KIND = "mgsta-cosim run record "
"""What the `format` field of every version of a record starts with."""
FORMAT = _KIND + "2"
"""The `format` field of a record (changes when a field changes meaning)."""
PACKAGES = ("mgsta-cosim", "fmpy", "numpy", "pythonfmu", "matplotlib")
"""The distributions whose versions a record holds (and Python's)."""
STOPPED, COMPLETE = "stopped early", "complete"
"""The status of a run stopped part-way (the reason says why), and of one
that reached its stop time but was not judged (interrupted before its
verdict); a judged run has its verdict's (study.verdict.STATUSES:
converged, not converged, diverged)."""


def describe(scenario: str, overrides: list[Override], step: float = PAPER_STEP) -> str:
    """What a run is, in words: "scenario 'paper'", and with overrides or a
    communication step other than the paper's "scenario 'paper' with
    controller.k1=40, controller.k2=13, h = 0.002 s".

    Parameters
    ----------
    scenario : a study scenario
    overrides : the Overrides that take effect
    step : the communication step, s (named if other than the paper's)
    """
    changes = [f"{o.name}={o.value!r}" for o in overrides]
    if step != PAPER_STEP:
        changes.append(f"h = {step:g} s")
    text = f"scenario '{scenario}'"
    return text + " with " + ", ".join(changes) if changes else text


def command_line(argv: list[str]) -> str:
    """The command line of the arguments `argv` (as typed, without the
    program), quoted for a POSIX shell: "mgsta-cosim run --set ..."."""
    return shlex.join(["mgsta-cosim", *argv])


def fmus_used(models: Path | str, chosen: dict[str, str]) -> dict[str, dict]:
    """instance -> {"implementation", "file", "sha256", "guid", "sources_sha256"}
    of the FMUs a run used.

    "sources_sha256" is the digest of the sources the FMU was built from
    (fmus.stamp.sources_digest of that tree, as the models folder's
    built_from.json records it; None for an FMU that record does not hold
    with this SHA-256), so a record can be matched to a source tree.

    Parameters
    ----------
    models : the folder of the FMUs
    chosen : the run's implementations, instance -> "native" or "python"
    """
    used = {}
    for instance, choice in chosen.items():
        path = Path(models) / FMU_FILES[instance][choice]
        identity = fmu_fingerprint(path)
        used[instance] = {"implementation": choice, **identity,
                          "sources_sha256": built_from(path, identity["sha256"])}
    return used


def package_versions() -> dict[str, str | None]:
    """The installed version of each distribution of PACKAGES (None if not
    installed) and "python", Python's version."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    versions["python"] = platform.python_version()
    return versions


def run_status(error: str | None, judged: Verdict | None) -> tuple[str, str | None]:
    """The (status, reason) of a run.

    Parameters
    ----------
    error : why the run stopped early, None if it did not
    judged : the Verdict of a run that reached its stop time (None if it did not)

    Returns
    -------
    (STOPPED, error), the verdict's (status, reason), or (COMPLETE, None)
    """
    if error:
        return STOPPED, error
    return (judged.status, judged.reason) if judged else (COMPLETE, None)


def json_metrics(values: dict[str, float] | None) -> dict[str, float | None] | None:
    """The summary `values` (metrics.summary's, or None) for JSON: a value
    that is not finite (a reaching time never reached) becomes None."""
    if values is None:
        return None
    return {key: value if math.isfinite(value) else None for key, value in values.items()}


def run_record(settings: RunSettings, argv: list[str], fmus: dict[str, dict], status: str,
               reason: str | None, metrics: dict | None, rows: int, started: datetime,
               wall_time: float, algorithm: str = "gauss-seidel", engine: dict | None = None) -> dict:
    """The record of a run as a JSON-ready dict.

    Parameters
    ----------
    settings : the run's RunSettings
    argv : its arguments as typed (without the program)
    fmus : `fmus_used`'s table
    status, reason : `run_status`'s
    metrics : metrics.summary's values (None for a run that stopped early)
    rows : the rows of its CSV
    started : its start (an aware datetime in UTC)
    wall_time : s from the start to the end of the run
    algorithm : the master's ("gauss-seidel" or "jacobi")
    engine : entries of the engine's options used (events, rates,
        record_every, real_time), added as they are (None: none)
    """
    used = {id(o) for o in settings.used()}
    return {
        "format": FORMAT,
        "name": settings.name,
        "title": describe(settings.scenario, settings.used(), settings.step),
        "command_line": command_line(argv),
        "argv": list(argv),
        "scenario": settings.scenario,
        "overrides": [{"name": o.name, "value": _json_number(o.value), "source": o.source,
                       "used": id(o) in used} for o in settings.overrides],
        "stop_time": settings.stop_time,
        "step": settings.step,
        "fmi": settings.fmi,
        "algorithm": algorithm,
        "fmus": fmus,
        "versions": package_versions(),
        "status": status,
        "reason": reason,
        "rows": rows,
        "metrics": json_metrics(metrics),
        "started": started.isoformat(),
        "wall_time": wall_time,
        **(engine or {}),
    }


def write_record(path: Path | str, record: dict) -> Path:
    """Write a record as JSON to a file.

    Parameters
    ----------
    path : the file
    record : run_record's

    Returns
    -------
    `path`, a Path
    """
    path = Path(path)
    path.write_text(json.dumps(record, indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return path


def record_title(table: Path | str) -> str | None:
    """The "title" of the run record beside the run table `table` (its
    `<name>.json`, run_record's), or None where there is no such record (no
    file, not JSON, not a run record of any FORMAT, or no title).

    Parameters
    ----------
    table : the run's CSV (or .mat, .parquet)
    """
    try:
        record = json.loads(Path(table).with_suffix(".json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not (isinstance(record, dict) and str(record.get("format", "")).startswith(_KIND)):
        return None
    title = record.get("title")
    return title if isinstance(title, str) and title else None


def _json_number(value: int | float) -> int | float | str:
    """`value` as JSON holds it: a finite number as it is, else its repr
    ("nan", "inf"; strict JSON has no such numbers)."""
    return value if math.isfinite(value) else repr(value)
