"""What a models folder was built from: a digest of the FMU sources, kept
beside the FMUs in BUILT_FROM with the SHA-256 of each FMU built, so that a
folder built by an older checkout (e.g. before a `git pull` that changed an
FMU) is rebuilt, not run stale, and a run's record can name the sources of
the FMUs it used (`built_from`). The GUIDs of the FMUs are derived from
their contents (`content_guid`): the same sources give the same FMU."""
from __future__ import annotations

import hashlib
import json
import uuid
from pathlib import Path

from ..cosim.fingerprint import sha256_file
from .toolchain import source_dir

__all__ = ["BUILT_FROM", "built_from", "content_guid", "sources_digest", "stale", "write_stamp"]

BUILT_FROM = "built_from.json"
"""The file in a models folder that records the digest it was built from."""

_SUFFIXES = (".py", ".c", ".h")


def _sources() -> dict[str, Path]:
    """The files an FMU build reads, by a name independent of where the
    package is installed: fmu_sources/ (slaves, C models, FMI core), the
    equations the slaves call and the builders in this package."""
    package = Path(__file__).resolve().parents[1]
    roots = {"fmu_sources": source_dir(), "equations": package / "equations",
             "fmus": package / "fmus"}
    return {f"{label}/{path.relative_to(root).as_posix()}": path
            for label, root in roots.items() for path in sorted(root.rglob("*"))
            if path.suffix in _SUFFIXES and "__pycache__" not in path.parts}


def sources_digest() -> str:
    """SHA-256 (hex) over the names and bytes of the FMU build's sources."""
    digest = hashlib.sha256()
    for name, path in sorted(_sources().items()):
        digest.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


def content_guid(*parts: bytes) -> str:
    """The GUID of an FMU whose contents are `parts`: a UUID (version 5 form,
    {8-4-4-4-12}) of the SHA-256 over the parts, each preceded by its length,
    so that the same contents give the same GUID and other ones another.

    Parameters
    ----------
    parts : the bytes that make the FMU what it is (its sources, its
        modelDescription without the GUID)
    """
    digest = hashlib.sha256()
    for part in parts:
        digest.update(len(part).to_bytes(8, "big") + part)
    return "{" + str(uuid.UUID(bytes=digest.digest()[:16], version=5)) + "}"


def write_stamp(dest: Path | str, fmu_files: list[str]) -> Path:
    """Record in folder `dest` that its FMUs were built from the current sources.

    Parameters
    ----------
    dest : the models folder
    fmu_files : the FMUs' file names (those in `dest` are recorded with their SHA-256)

    Returns
    -------
    the file written
    """
    dest = Path(dest)
    fmus = {name: sha256_file(dest / name) for name in fmu_files if (dest / name).is_file()}
    path = dest / BUILT_FROM
    path.write_text(json.dumps({"sources_sha256": sources_digest(), "fmus": fmus}, indent=1) + "\n")
    return path


def built_from(fmu: Path | str, sha256: str) -> str | None:
    """The digest of the sources (sources_digest's) the FMU file `fmu` was
    built from, as the BUILT_FROM beside it records; None when there is no
    such record or it does not hold this FMU with SHA-256 `sha256` (a file
    replaced after the build).

    Parameters
    ----------
    fmu : the FMU file
    sha256 : its SHA-256 (hex)
    """
    fmu = Path(fmu)
    try:
        recorded = json.loads((fmu.parent / BUILT_FROM).read_text())
        if recorded["fmus"][fmu.name] == sha256:
            return recorded["sources_sha256"]
    except (OSError, ValueError, KeyError, TypeError):
        pass
    return None


def stale(dest: Path | str, fmu_files: list[str]) -> str | None:
    """Why the FMUs in a folder must be rebuilt (a line), or None.

    None when none of them is there yet (a plain build), or when the folder's
    record matches the current sources.

    Parameters
    ----------
    dest : the models folder
    fmu_files : the FMUs' file names
    """
    dest = Path(dest)
    if not any((dest / name).is_file() for name in fmu_files):
        return None
    try:
        recorded = json.loads((dest / BUILT_FROM).read_text()).get("sources_sha256")
    except (OSError, ValueError, AttributeError):
        return f"its FMUs have no record of their sources ({BUILT_FROM})"
    if recorded != sources_digest():
        return "its FMUs were built from other sources than this mgsta-cosim's"
    return None
