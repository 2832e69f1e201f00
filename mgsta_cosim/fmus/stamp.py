"""What a models folder was built from: a digest of the FMU sources, kept
beside the FMUs in BUILT_FROM, so that a folder built by an older checkout
(e.g. before a `git pull` that changed an FMU) is rebuilt, not run stale."""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

from .toolchain import source_dir

__all__ = ["BUILT_FROM", "sources_digest", "stale", "write_stamp"]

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


def write_stamp(dest: Path | str) -> Path:
    """Record in folder `dest` that its FMUs were built from the current
    sources; returns the file written."""
    path = Path(dest) / BUILT_FROM
    path.write_text(json.dumps({"sources_sha256": sources_digest()}, indent=1) + "\n")
    return path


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
