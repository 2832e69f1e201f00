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
"""
from __future__ import annotations

import shutil
import tempfile
import zipfile
from pathlib import Path

from pythonfmu import FmuBuilder

from .. import equations
from .catalog import FmuSpec
from .toolchain import BuildError, compile_shared, fmi_headers, source_dir

__all__ = ["build_fmu", "install_status_shim"]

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


def _shim(fmu: Path, spec: FmuSpec, workdir: Path) -> None:
    """Rewrite the FMU file `fmu` with the status shim installed (`install_status_shim`).

    Parameters
    ----------
    fmu : the FMU file, rewritten in place
    spec : its FmuSpec
    workdir : a folder to compile in
    """
    with zipfile.ZipFile(fmu) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    install_status_shim(entries, spec.name, workdir)
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries.items():
            z.writestr(name, data)


def build_fmu(spec: FmuSpec, dest: Path) -> Path:
    """Build the pythonfmu FMU `spec` into folder `dest`.

    Stage the script, the glue and the equations, build with pythonfmu,
    install the shim.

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
        _shim(Path(fmu), spec, stage)
    return Path(fmu)
