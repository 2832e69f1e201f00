"""Build the project's FMUs into models/ (pythonfmu + a modelDescription fix).

Each FMU bundles its slave script, the shared glue `vector_slave.py` and a
copy of `mgsta_cosim.equations` as the package `mgsta_equations`, so the
FMU runs the very equations the rest of the project uses.

pythonfmu 0.7 writes no output dependencies and no InitialUnknowns, which
fails `fmpy validate` (pythonfmu #131) and hides direct feedthrough from
masters; `fix_model_structure` rewrites ModelStructure from the
declarations in FMU_SPECS.
"""
from __future__ import annotations

import shutil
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


FMU_SPECS = (
    FmuSpec("OmniRobot", "omnirobot_slave.py"),
    FmuSpec("MGSTAController", "mgsta_controller_slave.py",
            {out: ("q", "dq", "qd", "dqd") for out in ("nu", "u", "s")}),
    FmuSpec("Reference", "reference_slave.py"),
)


class BuildError(RuntimeError):
    """An FMU could not be built."""


def source_dir() -> Path:
    """Folder of the pythonfmu slave scripts (fmu_sources/)."""
    return Path(str(resources.files("mgsta_cosim.fmu_sources")))


def _vector_name(variable_name: str) -> str:
    return variable_name.split("[", 1)[0]


def fix_model_structure(fmu: Path, spec: FmuSpec) -> None:
    """Rewrite ModelStructure: Outputs with explicit dependencies (1-based
    indices of the inputs each output feeds through) and InitialUnknowns."""
    with zipfile.ZipFile(fmu) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    root = ET.fromstring(entries["modelDescription.xml"])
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
    ET.indent(root)
    entries["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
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
                project_files=[stage / "vector_slave.py", stage / "mgsta_equations"])
        except Exception as exc:  # pythonfmu raises bare exceptions
            raise BuildError(f"{spec.name}: pythonfmu failed: {exc}") from exc
    fix_model_structure(Path(fmu), spec)
    return Path(fmu)


def build_all(dest: Path | str = DEFAULT_MODELS, force: bool = True, log=print) -> dict[str, Path]:
    """Build every FMU into `dest` (skip existing ones unless `force`)."""
    dest = Path(dest)
    built = {}
    for spec in FMU_SPECS:
        target = dest / f"{spec.name}.fmu"
        if force or not target.is_file():
            log(f"building {target}")
            build_fmu(spec, dest)
        built[spec.name] = target
    return built
