"""Zip archives (FMUs, SSPs) that are the same bytes whenever their contents
are: members in sorted order, each with the time of `build_time`, Unix
permissions 0644 and deflate compression (zlib's default level), so that
two builds from the same sources can be compared by their SHA-256.

The time is $SOURCE_DATE_EPOCH (https://reproducible-builds.org) if it is
set, else 1980-01-01T00:00:00Z, the earliest a zip can hold.
"""
from __future__ import annotations

import os
import zipfile
from datetime import datetime, timezone
from pathlib import Path

from .errors import CoSimulationError

__all__ = ["SOURCE_DATE_EPOCH", "ZIP_EPOCH", "build_time", "write_zip"]

SOURCE_DATE_EPOCH = "SOURCE_DATE_EPOCH"
"""The environment variable of a build's time, s since 1970-01-01 UTC."""
ZIP_EPOCH = datetime(1980, 1, 1, tzinfo=timezone.utc)
"""The time a build has without $SOURCE_DATE_EPOCH (and the earliest a zip holds)."""
_MODE = 0o100644
"""A regular file, rw-r--r--, in a member's external attributes (<< 16)."""
_UNIX = 3
"""The zip 'made by' system of Unix (its permissions are read as Unix ones)."""


def build_time() -> datetime:
    """The time a build stamps its files with, an aware datetime in UTC
    ($SOURCE_DATE_EPOCH, whole seconds, not before ZIP_EPOCH; else ZIP_EPOCH).

    Raises
    ------
    CoSimulationError
        when $SOURCE_DATE_EPOCH is not a whole number of seconds
    """
    text = os.environ.get(SOURCE_DATE_EPOCH, "").strip()
    if not text:
        return ZIP_EPOCH
    try:
        seconds = int(text)
    except ValueError:
        raise CoSimulationError(f"${SOURCE_DATE_EPOCH} must be whole seconds since 1970, "
                                f"got {text!r}") from None
    return max(datetime.fromtimestamp(seconds, timezone.utc), ZIP_EPOCH)


def write_zip(path: Path | str, entries: dict[str, bytes]) -> Path:
    """Write the zip archive `path` holding `entries`, the same bytes for the same entries.

    Parameters
    ----------
    path : the archive written (replaced if it exists)
    entries : member name -> its bytes

    Returns
    -------
    `path`, a Path
    """
    path = Path(path)
    stamp = build_time().timetuple()[:6]
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=stamp)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = _UNIX
            info.external_attr = _MODE << 16
            z.writestr(info, entries[name])
    return path
