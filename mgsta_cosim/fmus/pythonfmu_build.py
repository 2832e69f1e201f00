"""Build the pythonfmu FMUs (OmniRobot, MGSTAController, Reference).

Each FMU bundles its slave script, the shared glue `vector_slave.py` and
`si_units.py` (its units) and a copy of `mgsta_cosim.equations` as the
package `mgsta_equations`, so the FMU runs the very equations the rest
of the project uses. The slave writes its own ModelStructure (pythonfmu
#131) and units (see vector_slave.py).

pythonfmu cannot return fmi2Error (any Python exception is fmi2Fatal and
destroys the instance): the FMU's linux64 binary is the small C
`status_shim.c`, compiled here, which forwards to pythonfmu's library and
returns fmi2Error for a call during which the slave logged an error.
pythonfmu's other platform binaries lack that shim and are left out.

pythonfmu stamps a fresh GUID and the time of the build into the
modelDescription and the zip: `identify` replaces them (a GUID derived from
the contents, the time of archive.build_time) and the archive is rewritten
by archive.write_zip, so the same sources give the same FMU.
"""
from __future__ import annotations

import re
import shutil
import tempfile
import zipfile
from pathlib import Path

from pythonfmu import FmuBuilder

from .. import equations
from ..cosim.archive import build_time, write_zip
from .catalog import FmuSpec
from .stamp import content_guid
from .toolchain import BuildError, compile_shared, fmi_headers, source_dir

__all__ = ["build_fmu", "identify", "install_status_shim"]

EQUATIONS = Path(equations.__file__).parent
GLUE = ("vector_slave.py", "si_units.py")
"""The modules of fmu_sources/ every slave imports, bundled into each FMU."""


def install_status_shim(entries: dict, model_identifier: str, workdir: Path) -> None:
    """Make binaries/linux64/<id>.so the status shim, pythonfmu's library its neighbour.

    The neighbour is pythonfmu-export.so; the unshimmed other platforms are dropped.

    Parameters
    ----------
    entries : archive name -> bytes of the FMU, changed in place
    model_identifier : the FMU's
    workdir : a folder to compile in

    Raises
    ------
    BuildError
        when pythonfmu produced no linux64 binary
    """
    binary = f"binaries/linux64/{model_identifier}.so"
    if binary not in entries:
        raise BuildError(f"{model_identifier}: pythonfmu produced no linux64 binary")
    shim = compile_shared([source_dir() / "status_shim.c"], workdir / "shim.so",
                          [fmi_headers()], ["-ldl"])
    entries["binaries/linux64/pythonfmu-export.so"] = entries.pop(binary)
    entries[binary] = shim.read_bytes()
    for name in [n for n in entries if n.startswith("binaries/") and "/linux64/" not in n]:
        del entries[name]


_GUID = re.compile(rb'(<fmiModelDescription\b[^>]*?\sguid=")[^"]*(")')
_DATE = re.compile(rb'(<fmiModelDescription\b[^>]*?\sgenerationDateAndTime=")[^"]*(")')


def identify(entries: dict) -> str:
    """Give the FMU `entries` the build's time and a GUID derived from its contents.

    generationDateAndTime becomes archive.build_time's; the GUID
    stamp.content_guid's of every other member (name and bytes, by name)
    and the modelDescription with that time and no GUID.

    Parameters
    ----------
    entries : archive name -> bytes of the FMU, its modelDescription.xml changed in place

    Returns
    -------
    the GUID

    Raises
    ------
    BuildError
        when the modelDescription has no guid or generationDateAndTime attribute
    """
    text = entries["modelDescription.xml"]
    stamp = build_time().isoformat(timespec="seconds").encode()
    text, dated = _DATE.subn(lambda m: m[1] + stamp + m[2], text, count=1)
    blank, named = _GUID.subn(lambda m: m[1] + m[2], text, count=1)
    if not (dated and named):
        raise BuildError("pythonfmu's modelDescription.xml has no guid or generationDateAndTime")
    others = [part for name in sorted(entries) if name != "modelDescription.xml"
              for part in (name.encode(), entries[name])]
    guid = content_guid(blank, *others)
    entries["modelDescription.xml"] = _GUID.sub(lambda m: m[1] + guid.encode() + m[2], text,
                                                count=1)
    return guid


def _finish(fmu: Path, spec: FmuSpec, workdir: Path) -> None:
    """Rewrite the FMU file `fmu` with the status shim installed
    (`install_status_shim`) and its identity `identify`'s, by archive.write_zip.

    Parameters
    ----------
    fmu : the FMU file, rewritten in place
    spec : its FmuSpec
    workdir : a folder to compile in
    """
    with zipfile.ZipFile(fmu) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    install_status_shim(entries, spec.name, workdir)
    identify(entries)
    write_zip(fmu, entries)


def build_fmu(spec: FmuSpec, dest: Path) -> Path:
    """Build the pythonfmu FMU `spec` into folder `dest`.

    Stage the script, the glue and the equations, build with pythonfmu,
    install the shim, give it its GUID and time (`identify`).

    Parameters
    ----------
    spec : the FmuSpec
    dest : the models folder

    Returns
    -------
    the FMU's path

    Raises
    ------
    BuildError
    """
    src = source_dir()
    script = src / spec.script
    if not script.is_file():
        raise BuildError(f"slave script not found: {script}")
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"mgsta_{spec.name}_") as tmp:
        stage = Path(tmp)
        shutil.copy2(script, stage / spec.script)
        for glue in GLUE:
            shutil.copy2(src / glue, stage / glue)
        shutil.copytree(EQUATIONS, stage / "mgsta_equations",
                        ignore=shutil.ignore_patterns("__pycache__"))
        try:
            fmu = FmuBuilder.build_FMU(
                stage / spec.script, dest=dest / f"{spec.name}.fmu",
                project_files=[*(stage / glue for glue in GLUE), stage / "mgsta_equations"],
                **spec.options)
        except Exception as exc:  # pythonfmu raises bare exceptions
            raise BuildError(f"{spec.name}: pythonfmu failed: {exc}") from exc
        _finish(Path(fmu), spec, stage)
    return Path(fmu)
