"""Build every FMU of the project into a models folder."""
from __future__ import annotations

from pathlib import Path

from .catalog import NATIVE_FMUS, PYTHON_FMUS
from .native_build import build_native
from .pythonfmu_build import build_fmu

__all__ = ["build_all"]


def build_all(dest: Path | str | None = None, force: bool = True, log=print) -> dict[str, Path]:
    """Build the pythonfmu FMUs, then their native twins, into `dest`
    (default: ./models at call time); skip existing ones unless `force`;
    `log(text)` reports each FMU built. Returns FMU name -> path."""
    dest = Path("models") if dest is None else Path(dest)
    built = {}
    for spec in PYTHON_FMUS:
        target = dest / f"{spec.name}.fmu"
        if force or not target.is_file():
            log(f"building {target}")
            build_fmu(spec, dest)
        built[spec.name] = target
    for spec in NATIVE_FMUS:
        target = dest / f"{spec.name}.fmu"
        if force or not target.is_file():
            log(f"building {target}")
            build_native(spec, dest, built[spec.twin])
        built[spec.name] = target
    return built
