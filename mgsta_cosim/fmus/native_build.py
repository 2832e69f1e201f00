"""Build a native C FMU: an FMU that loads in any FMI 2.0 host (no Python
in the process), with exactly the interface of its pythonfmu twin.

The interface is taken from the twin's modelDescription.xml: the same
variables (names, value references, causality, variability, start values,
descriptions, units), the same UnitDefinitions, DefaultExperiment and
ModelStructure, so one can replace the other.
From that XML this module generates the C variable table
`model_variables.h` (value references, types, start values, the GUID),
compiles it with the model's files (fmu_sources/native/<model>/: its
equations and its hooks) and the generic FMI 2.0 layer
(fmu_sources/native/core/) into binaries/<platform> (this machine's by
the system compiler, others by zig: platforms.py), and ships every C source
plus the FMI 2.0 headers flat in sources/ (listed in SourceFiles), so that
another tool or platform can compile the FMU itself.
"""
from __future__ import annotations

import copy
import datetime
import shutil
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from .catalog import NativeSpec
from .platforms import PLATFORMS, cross_compile, host_platform
from .toolchain import BuildError, compile_shared, fmi_headers, source_dir

__all__ = ["build_native", "binary_path", "model_description", "variables_header", "description_root",
           "native_sources", "CORE"]

CORE = "core"
"""Folder of the generic FMI 2.0 layer in fmu_sources/native/."""
FMI_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
GENERATED_HEADER = "model_variables.h"
EXPORT_FLAGS = ("-fvisibility=hidden",)
"""Only the fmi2* functions are exported (the FMI headers' FMI2_Export marks
them visible): the model's own functions (model_step, mgsta_*, robot_*)
cannot clash with another FMU's or the host's in one process."""

CAUSALITIES = {"input": "CAUSALITY_INPUT", "output": "CAUSALITY_OUTPUT",
               "parameter": "CAUSALITY_PARAMETER"}
TYPES = {"Real": "TYPE_REAL", "Integer": "TYPE_INTEGER"}


def native_sources(spec: NativeSpec) -> list[Path]:
    """The hand-written C files of the native FMU `spec`: its model folder's
    and the core's (*.c and *.h), sorted by name within each folder."""
    native = source_dir() / "native"
    files = []
    for folder in (native / spec.folder, native / CORE):
        found = sorted([*folder.glob("*.c"), *folder.glob("*.h")])
        if not found:
            raise BuildError(f"{spec.name}: no C sources in {folder}")
        files += found
    return files


def description_root(fmu: Path) -> ET.Element:
    """The root element of the modelDescription.xml inside FMU file `fmu`."""
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def _type(var: ET.Element) -> ET.Element | None:
    """The Real or Integer element of a ScalarVariable."""
    return next((e for e in var if e.tag in TYPES), None)


def _variables(root: ET.Element) -> list[ET.Element]:
    model = root.get("modelName")
    variables = root.find("ModelVariables").findall("ScalarVariable")
    for index, var in enumerate(variables):
        if var.get("valueReference") != str(index) or _type(var) is None:
            raise BuildError(f"{model}: variable {var.get('name')} is not a Real or Integer with "
                             f"value reference {index}; the native table needs 0..n-1 in order")
        if var.get("causality") not in CAUSALITIES:
            raise BuildError(f"{model}: causality {var.get('causality')} of "
                             f"{var.get('name')} is not supported")
    return variables


def model_description(python_root: ET.Element, guid: str, name: str,
                      sources: list[str]) -> ET.Element:
    """The native FMU's modelDescription: the twin's, with the native model's identity.

    The native model's `name`, `guid`, tool, co-simulation capabilities and
    SourceFiles replace the twin's.

    Parameters
    ----------
    python_root : the twin's root element
    guid : the native FMU's GUID
    name : the native model's name
    sources : the C file names, for SourceFiles
    """
    root = copy.deepcopy(python_root)
    _variables(root)
    root.set("modelName", name)
    root.set("guid", guid)
    root.set("generationTool", "mgsta-cosim native C build")
    root.set("generationDateAndTime",
             datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"))
    root.set("description", f"{python_root.get('description', '')} (native C)".strip())
    cs = root.find("CoSimulation")
    cs.attrib.clear()
    cs.attrib.update({
        "modelIdentifier": name, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true"})
    for child in list(cs):
        cs.remove(child)
    files = ET.SubElement(cs, "SourceFiles")
    for source in sources:
        ET.SubElement(files, "File", name=source)
    ET.indent(root)
    return root


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def variables_header(root: ET.Element) -> str:
    """model_variables.h of the modelDescription `root` (the core includes it
    by this name).

    GUID, one VR_<vector> per vector (its first value reference) and the table
    of every variable with its type and start.
    """
    rows, first = [], {}
    for vr, var in enumerate(_variables(root)):
        name, value = var.get("name"), _type(var)
        vector = name.split("[", 1)[0]
        first.setdefault(vector, vr)
        start = float(value.get("start", "0"))
        rows.append(f"    {{{_c_string(name)}, {_c_string(vector)}, "
                    f"{CAUSALITIES[var.get('causality')]}, {TYPES[value.tag]}, {start!r}}},")
    defines = [f"#define VR_{vector} {vr}" for vector, vr in first.items()]
    return "\n".join([
        f"/* Generated by mgsta_cosim/fmus/native_build.py from {root.get('modelName')}'s "
        "modelDescription.xml:",
        " * do not edit. Value references are the indices of VARIABLES, defined",
        " * where MODEL_VARIABLES_TABLE is (the FMI core only). */",
        "#ifndef MODEL_VARIABLES_H", "#define MODEL_VARIABLES_H", "",
        f"#define MODEL_GUID {_c_string(root.get('guid'))}",
        f"#define N_VARIABLES {len(rows)}", "", *defines, "",
        "typedef enum { CAUSALITY_INPUT, CAUSALITY_OUTPUT, CAUSALITY_PARAMETER } Causality;",
        "typedef enum { TYPE_REAL, TYPE_INTEGER } VariableType;", "",
        "typedef struct {",
        "    const char *name;     /* e.g. \"Theta[2]\" */",
        "    const char *vector;   /* e.g. \"Theta\" */",
        "    Causality causality;",
        "    VariableType type;    /* its value is a double either way (Integers exactly) */",
        "    double start;         /* outputs: 0 (computed) */",
        "} Variable;", "",
        "#ifdef MODEL_VARIABLES_TABLE",
        "static const Variable VARIABLES[N_VARIABLES] = {", *rows, "};",
        "#endif", "",
        "#endif", ""])


def _stage(spec: NativeSpec, root: ET.Element, folder: Path) -> list[Path]:
    """Write every file of sources/ into `folder`; returns their paths.

    Parameters
    ----------
    spec : the NativeSpec
    root : its modelDescription, for the generated variables header
    folder : the staging folder
    """
    paths = [Path(shutil.copy2(path, folder / path.name)) for path in native_sources(spec)]
    paths += [Path(shutil.copy2(fmi_headers() / name, folder / name)) for name in FMI_HEADERS]
    generated = folder / GENERATED_HEADER
    generated.write_text(variables_header(root))
    return paths + [generated]


def binary_path(platform: str, model: str) -> str:
    """The archive path of a binary in an FMU.

    Parameters
    ----------
    platform : a platforms.PLATFORMS folder
    model : the model identifier
    """
    return f"binaries/{platform}/{model}{PLATFORMS[platform].extension}"


def _compile(model: str, c_files: list[Path], stage: Path, platforms) -> dict[str, Path]:
    """Each platform's binary of `model`: platform -> path.

    Parameters
    ----------
    model : the model identifier
    c_files : the staged C files
    stage : the staging folder (its headers; a subfolder per platform)
    platforms : the platforms.PLATFORMS folders
    """
    host, binaries = host_platform(), {}
    for name in platforms:
        out = stage / name / f"{model}{PLATFORMS[name].extension}"
        out.parent.mkdir()
        if name == host:
            binaries[name] = compile_shared(c_files, out, [stage], ["-lm"], EXPORT_FLAGS)
        else:
            binaries[name] = cross_compile(name, c_files, out, [stage], EXPORT_FLAGS)
    if host == "aarch64-linux" and host in binaries and "linux64" not in binaries:
        binaries["linux64"] = binaries[host]   # FMPy 0.3 loads an FMI 2.0 FMU on aarch64 from linux64
    return binaries


def build_native(spec: NativeSpec, dest: Path | str, python_fmu: Path | str,
                 platforms=None) -> Path:
    """Build the native FMU `spec` into folder `dest` with the interface of its twin.

    Parameters
    ----------
    spec : the NativeSpec
    dest : the models folder
    python_fmu : the twin's FMU file
    platforms : the binaries/ folders to compile (platforms.PLATFORMS names);
        None: this machine's. Its own is compiled with the system compiler,
        the others with zig (platforms.cross_compile)

    Returns
    -------
    its path

    Raises
    ------
    BuildError
    """
    dest, python_fmu = Path(dest), Path(python_fmu)
    if not python_fmu.is_file():
        raise BuildError(f"{spec.name} takes its interface from {python_fmu}, which does not exist")
    c_files = [p.name for p in native_sources(spec) if p.suffix == ".c"]
    root = model_description(description_root(python_fmu), "{" + str(uuid.uuid4()) + "}",
                             spec.name, c_files)
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / f"{spec.name}.fmu"
    with tempfile.TemporaryDirectory(prefix=f"mgsta_{spec.name}_") as tmp:
        stage = Path(tmp)
        sources = _stage(spec, root, stage)
        binaries = _compile(spec.name, [stage / name for name in c_files], stage,
                            platforms or (host_platform(),))
        with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml",
                       ET.tostring(root, encoding="UTF-8", xml_declaration=True))
            for name, binary in binaries.items():
                z.write(binary, binary_path(name, spec.name))
            for path in sources:
                z.write(path, f"sources/{path.name}")
    return target
