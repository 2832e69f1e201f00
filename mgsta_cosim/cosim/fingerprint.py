"""What identifies an FMU file: the SHA-256 of its bytes and the GUID of its
modelDescription (for a run's record of the FMUs it used)."""
from __future__ import annotations

import hashlib
from pathlib import Path

from .errors import CoSimulationError
from .instance import read_description

__all__ = ["sha256_file", "fmu_fingerprint"]

_CHUNK = 1 << 20
"""Bytes hashed per read (1 MiB)."""


def sha256_file(path: Path | str) -> str:
    """The SHA-256 of the file at `path`, as 64 lowercase hex digits."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(_CHUNK), b""):
            digest.update(chunk)
    return digest.hexdigest()


def fmu_fingerprint(fmu: Path | str) -> dict[str, str]:
    """The identity of the FMU file `fmu` (a path).

    Returns
    -------
    {"file": its name, "sha256": the SHA-256 of the file, "guid": the guid of
    its modelDescription}

    Raises
    ------
    CoSimulationError
        (one line naming the file) for a file that is not a loadable FMU
    """
    path = Path(fmu)
    try:
        guid = read_description(path).guid
    except CoSimulationError as exc:
        raise CoSimulationError(f"{path.name}: {exc}") from None
    return {"file": path.name, "sha256": sha256_file(path), "guid": guid}
