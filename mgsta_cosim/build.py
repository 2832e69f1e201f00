"""Build the project's FMUs into models/ (pythonfmu + a modelDescription fix).

Each FMU bundles its slave script, the shared glue `vector_slave.py` and a
copy of `mgsta_cosim.equations` as the package `mgsta_equations`, so the
FMU runs the very equations the rest of the project uses.

Two fixes on top of pythonfmu 0.7:
- it writes no output dependencies and no InitialUnknowns, which fails
  `fmpy validate` (pythonfmu #131) and hides direct feedthrough from
  masters: `fix_model_structure` rewrites ModelStructure from FMU_SPECS;
- it cannot return fmi2Error (any Python exception is fmi2Fatal and
  destroys the instance): the FMU's linux64 binary is the small C
  `status_shim.c`, compiled here, which forwards to pythonfmu's library
  and returns fmi2Error for a call during which the slave logged an error.
  pythonfmu's other platform binaries lack that shim and are left out.
"""
from __future__ import annotations

import shutil
import subprocess
import sysconfig
import tempfile
import zipfile
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from xml.etree import ElementTree as ET

EQUATIONS = Path(__file__).with_name("equations")
DEFAULT_MODELS = Path.cwd() / "models"


@dataclass(frozen=True)
class FmuSpec:
    """One pythonfmu FMU: its slave script and its direct feedthrough.

    feedthrough maps an output vector name to the input vectors it depends
    on directly; outputs not listed depend on no input.
    """

    name: str
    script: str
    feedthrough: dict = field(default_factory=dict)
    options: dict = field(default_factory=dict)  # CoSimulation flags for pythonfmu


FMU_SPECS = (
    FmuSpec("OmniRobot", "omnirobot_slave.py"),
    FmuSpec("MGSTAController", "mgsta_controller_slave.py",
            {out: ("q", "dq", "qd", "dqd") for out in ("nu", "u", "s")},
            {"canGetAndSetFMUstate": True, "canSerializeFMUstate": True}),
    FmuSpec("Reference", "reference_slave.py"),
)


class BuildError(RuntimeError):
    """An FMU could not be built."""


def source_dir() -> Path:
    """Folder of the pythonfmu slave scripts (fmu_sources/)."""
    return Path(str(resources.files("mgsta_cosim.fmu_sources")))


def _vector_name(variable_name: str) -> str:
    return variable_name.split("[", 1)[0]


def fmi_headers() -> Path:
    """The FMI 2.0 C headers that ship with fmpy."""
    import fmpy

    return Path(fmpy.__file__).with_name("c-code")


def compile_shared(sources: list[Path], output: Path, includes: list[Path] = (), libs=()) -> Path:
    """Compile C sources into a shared library with the system C compiler."""
    cc = sysconfig.get_config_var("CC") or "cc"
    cmd = [cc.split()[0], "-shared", "-fPIC", "-O2", "-std=c99", "-Wall",
           *[f"-I{i}" for i in includes], "-o", str(output), *map(str, sources), *libs]
    try:
        subprocess.run(cmd, check=True, capture_output=True, text=True)
    except FileNotFoundError as exc:
        raise BuildError(f"no C compiler found ({cmd[0]}): install gcc") from exc
    except subprocess.CalledProcessError as exc:
        raise BuildError(f"compiling {output.name} failed:\n{exc.stderr.strip()}") from exc
    return output


def install_status_shim(entries: dict, model_identifier: str, workdir: Path) -> None:
    """Make binaries/linux64/<id>.so the status shim, pythonfmu's library
    its neighbour pythonfmu-export.so; drop the unshimmed other platforms."""
    binary = f"binaries/linux64/{model_identifier}.so"
    if binary not in entries:
        raise BuildError(f"{model_identifier}: pythonfmu produced no linux64 binary")
    shim = compile_shared([source_dir() / "status_shim.c"], workdir / "shim.so",
                          [fmi_headers()], ["-ldl"])
    entries["binaries/linux64/pythonfmu-export.so"] = entries.pop(binary)
    entries[binary] = shim.read_bytes()
    for name in [n for n in entries if n.startswith("binaries/") and "/linux64/" not in n]:
        del entries[name]


def fix_model_structure(root: ET.Element, spec: FmuSpec) -> None:
    """Rewrite ModelStructure: Outputs with explicit dependencies (1-based
    indices of the inputs each output feeds through) and InitialUnknowns."""
    variables = root.find("ModelVariables").findall("ScalarVariable")
    inputs, outputs = {}, []
    for index, var in enumerate(variables, start=1):
        causality = var.get("causality")
        if causality == "input":
            inputs.setdefault(_vector_name(var.get("name")), []).append(index)
        elif causality == "output":
            outputs.append((index, _vector_name(var.get("name"))))
    unknown_vectors = set(spec.feedthrough) - {name for _, name in outputs}
    unknown_inputs = {i for deps in spec.feedthrough.values() for i in deps} - set(inputs)
    if unknown_vectors or unknown_inputs:
        raise BuildError(f"{spec.name}: feedthrough names unknown variables "
                         f"{sorted(unknown_vectors | unknown_inputs)}")

    old = root.find("ModelStructure")
    position = list(root).index(old)
    root.remove(old)
    structure = ET.Element("ModelStructure")
    root.insert(position, structure)
    out_node = ET.SubElement(structure, "Outputs")
    init_node = ET.SubElement(structure, "InitialUnknowns")
    for index, name in outputs:
        deps = sorted(i for vec in spec.feedthrough.get(name, ()) for i in inputs[vec])
        ET.SubElement(out_node, "Unknown", index=str(index),
                      dependencies=" ".join(map(str, deps)))
        ET.SubElement(init_node, "Unknown", index=str(index))


def finish_fmu(fmu: Path, spec: FmuSpec, workdir: Path) -> None:
    """Apply both fixes to a pythonfmu-built FMU in place."""
    with zipfile.ZipFile(fmu) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    root = ET.fromstring(entries["modelDescription.xml"])
    fix_model_structure(root, spec)
    ET.indent(root)
    entries["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    install_status_shim(entries, spec.name, workdir)
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in entries.items():
            z.writestr(name, data)


def build_fmu(spec: FmuSpec, dest: Path) -> Path:
    """Stage script + glue + equations, build with pythonfmu, fix the XML."""
    from pythonfmu import FmuBuilder

    src = source_dir()
    script = src / spec.script
    if not script.is_file():
        raise BuildError(f"slave script not found: {script}")
    dest.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"mgsta_{spec.name}_") as tmp:
        stage = Path(tmp)
        shutil.copy2(script, stage / spec.script)
        shutil.copy2(src / "vector_slave.py", stage / "vector_slave.py")
        shutil.copytree(EQUATIONS, stage / "mgsta_equations",
                        ignore=shutil.ignore_patterns("__pycache__"))
        try:
            fmu = FmuBuilder.build_FMU(
                stage / spec.script, dest=dest / f"{spec.name}.fmu",
                project_files=[stage / "vector_slave.py", stage / "mgsta_equations"],
                **spec.options)
        except Exception as exc:  # pythonfmu raises bare exceptions
            raise BuildError(f"{spec.name}: pythonfmu failed: {exc}") from exc
        finish_fmu(Path(fmu), spec, stage)
    return Path(fmu)


def build_all(dest: Path | str = DEFAULT_MODELS, force: bool = True, log=print) -> dict[str, Path]:
    """Build every FMU into `dest` (skip existing ones unless `force`): the
    pythonfmu ones, then the native controller (native.py) with the Python
    controller's interface."""
    dest = Path(dest)
    built = {}
    for spec in FMU_SPECS:
        target = dest / f"{spec.name}.fmu"
        if force or not target.is_file():
            log(f"building {target}")
            build_fmu(spec, dest)
        built[spec.name] = target
    from .native import NATIVE, PYTHON, build_native

    target = dest / f"{NATIVE}.fmu"
    if force or not target.is_file():
        log(f"building {target}")
        build_native(dest, built[PYTHON])
    built[NATIVE] = target
    from .study import write_closed_loop

    built["ClosedLoop"] = write_closed_loop(dest, force, log)
    return built
