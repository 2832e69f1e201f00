"""Build every FMU of the project into a models folder."""
from __future__ import annotations

from pathlib import Path

from .catalog import FMI3_FMUS, NATIVE_FMUS, PYTHON_FMUS, NativeSpec
from .native_build import build_native
from .pythonfmu_build import build_fmu
from .stamp import stale, write_stamp

__all__ = ["build_all", "fmu_files"]


def build_all(dest: Path | str | None = None, force: bool = True, log=print,
              platforms=None) -> dict[str, Path]:
    """Build the pythonfmu FMUs, then their native twins (FMI 2.0, then FMI 3.0), into `dest`.

    Existing ones are skipped unless `force`, or unless they were built from
    other sources (stamp.stale: then all are rebuilt).

    Parameters
    ----------
    dest : the models folder, default ./models at call time
    force : rebuild the FMUs that exist, default True
    log : log(text) reports each FMU built, default print
    platforms : the native FMUs' binaries/ folders (platforms.PLATFORMS
        names), default None: this machine's

    Returns
    -------
    FMU name -> path
    """
    dest = Path("models") if dest is None else Path(dest)
    reason = None if force else stale(dest, fmu_files())
    if reason:
        log(f"rebuilding the FMUs in {dest}: {reason}")
    force = force or reason is not None
    built, changed = {}, False
    for spec in (*PYTHON_FMUS, *NATIVE_FMUS, *FMI3_FMUS):   # a native twin after its Python twin
        target = dest / f"{spec.name}.fmu"
        if force or not target.is_file():
            log(f"building {target}")
            if isinstance(spec, NativeSpec):
                build_native(spec, dest, built[spec.twin], platforms)
            else:
                build_fmu(spec, dest)
            changed = True
        built[spec.name] = target
    if changed:
        write_stamp(dest, fmu_files())
    return built


def fmu_files() -> list[str]:
    """The file names of every FMU build_all builds."""
    return [f"{spec.name}.fmu" for spec in (*PYTHON_FMUS, *NATIVE_FMUS, *FMI3_FMUS)]
