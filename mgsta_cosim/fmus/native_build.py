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

An FMI 3.0 twin (catalog.FMI3_FMUS, NativeSpec.fmi "3.0") is the same C
model on the core's FMI 3.0 glue (core/fmi3_core.c), with the variable
table of the same twin XML, and an FMI 3.0 modelDescription made from it
(fmi3_model_description): every vector `q[1]..q[n]` one array variable `q`
with <Dimension start="n"/> at its first element's value reference; its
binaries in the FMI 3.0 platform folders (FMI3_FOLDERS) and its sources
listed in sources/buildDescription.xml.
"""
from __future__ import annotations

import copy
import shutil
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from ..cosim.archive import build_time, write_zip
from .catalog import NativeSpec
from .platforms import PLATFORMS, cross_compile, host_platform
from .stamp import content_guid
from .toolchain import BuildError, compile_shared, fmi_headers, source_dir

__all__ = ["build_native", "native_guid", "binary_path", "model_description", "variables_header", "description_root",
           "native_sources", "fmi3_model_description", "build_description", "fmi3_binary_paths",
           "CORE", "GLUES", "FMI3_FOLDERS"]

CORE = "core"
"""Folder of the generic core in fmu_sources/native/: the shared part and
one glue per FMI version."""
GLUES = {"2.0": "fmi2_core", "3.0": "fmi3_core"}
"""FMI version -> the stem of the core's glue for it (its .c and .h)."""
FMI_HEADERS = {"2.0": ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h"),
               "3.0": ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")}
FMI3_FOLDERS = {"linux64": ("x86_64-linux",), "aarch64-linux": ("aarch64-linux",),
                "win64": ("x86_64-windows",), "darwin64": ("x86_64-darwin", "aarch64-darwin")}
"""platforms.PLATFORMS folder -> its FMI 3.0 binaries/ folders (darwin64's
universal dylib: one thin dylib per CPU, in the order of its targets)."""
FMI3_TYPES = {"Real": "Float64", "Integer": "Int32"}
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
    and the core's (*.c and *.h) but the glues of the other FMI versions,
    sorted by name within each folder."""
    native = source_dir() / "native"
    other_glues = {stem for fmi, stem in GLUES.items() if fmi != spec.fmi}
    files = []
    for folder in (native / spec.folder, native / CORE):
        found = sorted(p for p in [*folder.glob("*.c"), *folder.glob("*.h")]
                       if p.stem not in other_glues)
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
    root.set("generationDateAndTime", build_time().isoformat(timespec="seconds"))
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
    of every variable with its type, start and (at a vector's first element)
    the vector's length.
    """
    rows, first = [], {}
    variables = _variables(root)
    vectors = [var.get("name").split("[", 1)[0] for var in variables]
    for vr, var in enumerate(variables):
        name, value, vector = var.get("name"), _type(var), vectors[vr]
        first.setdefault(vector, vr)
        start = float(value.get("start", "0"))
        size = 0 if vr and vectors[vr - 1] == vector else \
            next((n for n in range(1, len(vectors) - vr) if vectors[vr + n] != vector),
                 len(vectors) - vr)
        rows.append(f"    {{{_c_string(name)}, {_c_string(vector)}, "
                    f"{CAUSALITIES[var.get('causality')]}, {TYPES[value.tag]}, {start!r}, "
                    f"{size}}},")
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
        "    unsigned size;        /* its vector's length at its first element, 0 after */",
        "} Variable;", "",
        "#ifdef MODEL_VARIABLES_TABLE",
        "static const Variable VARIABLES[N_VARIABLES] = {", *rows, "};",
        "#endif", "",
        "#endif", ""])


def _arrays(root: ET.Element) -> list[list[ET.Element]]:
    """The twin's variables grouped as FMI 3.0 variables: each vector's
    elements `v[1]..v[n]` (consecutive, in order) one group, a scalar alone.

    Parameters
    ----------
    root : the twin's (FMI 2.0) modelDescription root

    Raises
    ------
    BuildError
        when a vector's elements are not v[1]..v[n] in value-reference order
    """
    groups, index = [], {}
    for var in _variables(root):
        name = var.get("name")
        vector = name.split("[", 1)[0]
        if vector in index and index[vector] != len(groups) - 1:
            raise BuildError(f"{root.get('modelName')}: the elements of {vector} are not "
                             "consecutive; an FMI 3.0 array needs them in order")
        if vector not in index:
            index[vector] = len(groups)
            groups.append([])
        groups[-1].append(var)
    for group in groups:
        names = [v.get("name") for v in group]
        vector = names[0].split("[", 1)[0]
        if names != [vector] and names != [f"{vector}[{k}]" for k in range(1, len(names) + 1)]:
            raise BuildError(f"{root.get('modelName')}: {', '.join(names)} is not one scalar or "
                             f"{vector}[1]..{vector}[{len(names)}]")
    return groups


def _fmi3_variable(group: list[ET.Element]) -> ET.Element:
    """The FMI 3.0 variable of one group of _arrays: its first element's
    value reference, causality, variability and description; its start
    values; a <Dimension> for a vector; the unit if every element has it
    (a vector of mixed units, e.g. q in m, m, rad, has none: its
    description names them).

    Parameters
    ----------
    group : the twin's ScalarVariables of one FMI 3.0 variable
    """
    first, typed = group[0], [_type(v) for v in group]
    name = first.get("name").split("[", 1)[0]
    var = ET.Element(FMI3_TYPES[typed[0].tag], name=name, valueReference=first.get("valueReference"))
    for key in ("description", "causality", "variability", "initial"):
        if first.get(key) is not None:
            var.set(key, first.get(key))
    units = {t.get("unit") for t in typed}
    if len(units) == 1 and None not in units:
        var.set("unit", units.pop())
    if typed[0].get("start") is not None:
        var.set("start", " ".join(t.get("start") for t in typed))
    if first.get("name") != name:
        ET.SubElement(var, "Dimension", start=str(len(group)))
    return var


def _fmi3_unknowns(python_root: ET.Element, kind: str, tag: str, array_vr: dict) -> list[ET.Element]:
    """The FMI 3.0 ModelStructure elements `tag` (Output, InitialUnknown) of
    the twin's ModelStructure/`kind` (Outputs, InitialUnknowns): one per
    array, its dependencies the union of its elements' as FMI 3.0 value
    references (no dependencies attribute if an element has none: all).

    Parameters
    ----------
    python_root : the twin's root element
    kind : the FMI 2.0 ModelStructure child
    tag : the FMI 3.0 element
    array_vr : FMI 2.0 value reference -> the FMI 3.0 variable's value reference
    """
    variables = _variables(python_root)
    listed = python_root.find("ModelStructure").find(kind)
    found = {}
    for unknown in [] if listed is None else list(listed):
        vr = array_vr[int(variables[int(unknown.get("index")) - 1].get("valueReference"))]
        deps = unknown.get("dependencies")
        known = None if deps is None else {array_vr[int(variables[int(k) - 1].get("valueReference"))]
                                           for k in deps.split()}
        if vr in found and (found[vr] is None or known is None):
            found[vr] = None
        else:
            found[vr] = known if vr not in found else found[vr] | known
    elements = []
    for vr, deps in found.items():
        element = ET.Element(tag, valueReference=str(vr))
        if deps is not None:
            element.set("dependencies", " ".join(map(str, sorted(deps))))
        elements.append(element)
    return elements


def fmi3_model_description(python_root: ET.Element, guid: str, name: str) -> ET.Element:
    """The FMI 3.0 twin's modelDescription, made from the twin's FMI 2.0 one.

    The same variables (every vector one array, _arrays and _fmi3_variable)
    after the independent variable `time` (value reference n, after the
    twin's 0..n-1; core/fmi3_core.c, TIME_VR), UnitDefinitions, LogCategories, DefaultExperiment and ModelStructure
    (Output and InitialUnknown per array), the instantiation token `guid`
    and the core's co-simulation capabilities.

    Parameters
    ----------
    python_root : the twin's root element
    guid : the instantiation token
    name : the model identifier
    """
    groups = _arrays(python_root)
    array_vr = {int(v.get("valueReference")): int(group[0].get("valueReference"))
                for group in groups for v in group}
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": name, "instantiationToken": guid,
        "description": f"{python_root.get('description', '')} (native C, FMI 3.0)".strip(),
        "generationTool": "mgsta-cosim native C build",
        "generationDateAndTime": build_time().isoformat(timespec="seconds"),
        "variableNamingConvention": "structured"})
    for key in ("author", "version", "copyright", "license"):
        if python_root.get(key) is not None:
            root.set(key, python_root.get(key))
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": name, "needsExecutionTool": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "true",
        "canSerializeFMUState": "true", "canHandleVariableCommunicationStepSize": "true",
        "hasEventMode": "false", "providesIntermediateUpdate": "false",
        "mightReturnEarlyFromDoStep": "false"})
    for tag in ("UnitDefinitions", "LogCategories", "DefaultExperiment"):
        if python_root.find(tag) is not None:
            root.append(copy.deepcopy(python_root.find(tag)))
    variables = ET.SubElement(root, "ModelVariables")
    time = ET.SubElement(variables, "Float64", name="time", valueReference=str(len(array_vr)),
                         causality="independent", variability="continuous",
                         description="simulation time (s)")
    if python_root.find("UnitDefinitions/Unit[@name='s']") is not None:
        time.set("unit", "s")
    variables.extend(_fmi3_variable(group) for group in groups)
    structure = ET.SubElement(root, "ModelStructure")
    structure.extend(_fmi3_unknowns(python_root, "Outputs", "Output", array_vr))
    structure.extend(_fmi3_unknowns(python_root, "InitialUnknowns", "InitialUnknown", array_vr))
    ET.indent(root)
    return root


def build_description(name: str, sources: list[str]) -> ET.Element:
    """sources/buildDescription.xml of an FMI 3.0 FMU: one C99 build of the
    C files `sources` (in sources/, with their headers).

    Parameters
    ----------
    name : the model identifier
    sources : the C file names
    """
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    files = ET.SubElement(ET.SubElement(root, "BuildConfiguration", modelIdentifier=name),
                          "SourceFileSet", language="C99")
    for source in sources:
        ET.SubElement(files, "SourceFile", name=source)
    ET.indent(root)
    return root


def _stage(spec: NativeSpec, table_root: ET.Element, folder: Path) -> list[Path]:
    """Write every file of sources/ into `folder`; returns their paths.

    Parameters
    ----------
    spec : the NativeSpec
    table_root : the FMI 2.0 modelDescription of its variable table (the
        generated variables header), with its GUID
    folder : the staging folder
    """
    paths = [Path(shutil.copy2(path, folder / path.name)) for path in native_sources(spec)]
    paths += [Path(shutil.copy2(fmi_headers() / name, folder / name))
              for name in FMI_HEADERS[spec.fmi]]
    generated = folder / GENERATED_HEADER
    generated.write_text(variables_header(table_root))
    return paths + [generated]


def binary_path(platform: str, model: str) -> str:
    """The archive path of a binary in an FMI 2.0 FMU.

    Parameters
    ----------
    platform : a platforms.PLATFORMS folder
    model : the model identifier
    """
    return f"binaries/{platform}/{model}{PLATFORMS[platform].extension}"


def fmi3_binary_paths(platform: str, model: str) -> list[str]:
    """The archive paths of a platform's binaries in an FMI 3.0 FMU
    (FMI3_FOLDERS: two thin dylibs for darwin64).

    Parameters
    ----------
    platform : a platforms.PLATFORMS folder
    model : the model identifier
    """
    return [f"binaries/{folder}/{model}{PLATFORMS[platform].extension}"
            for folder in FMI3_FOLDERS[platform]]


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


def _archived(spec: NativeSpec, binaries: dict[str, Path], platforms) -> dict[str, Path]:
    """The binaries of _compile by their archive paths: binary_path for FMI
    2.0; for FMI 3.0 fmi3_binary_paths of the platforms built (not the
    linux64 copy of an aarch64 build, an FMI 2.0 need), darwin64 as the
    thin slices cross_compile joined.

    Parameters
    ----------
    spec : the NativeSpec
    binaries : platform -> binary, as _compile returns them
    platforms : the platforms built
    """
    if spec.fmi == "2.0":
        return {binary_path(name, spec.name): path for name, path in binaries.items()}
    archived = {}
    for name in platforms:
        out, targets = binaries[name], PLATFORMS[name].targets
        files = [out] if len(targets) == 1 else [out.parent / target / out.name for target in targets]
        archived.update(zip(fmi3_binary_paths(name, spec.name), files))
    return archived


def build_native(spec: NativeSpec, dest: Path | str, python_fmu: Path | str,
                 platforms=None) -> Path:
    """Build the native FMU `spec` into folder `dest` with the interface of its twin
    (FMI 2.0, or that interface in FMI 3.0 form: spec.fmi).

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
    guid = native_guid(spec, python_fmu)
    python_root = description_root(python_fmu)
    table = model_description(python_root, guid, spec.name, c_files)
    root, extra = table, {}
    if spec.fmi == "3.0":
        root = fmi3_model_description(python_root, guid, spec.name)
        extra["sources/buildDescription.xml"] = build_description(spec.name, c_files)
    dest.mkdir(parents=True, exist_ok=True)
    target = dest / f"{spec.name}.fmu"
    with tempfile.TemporaryDirectory(prefix=f"mgsta_{spec.name}_") as tmp:
        stage = Path(tmp)
        sources = _stage(spec, table, stage)
        platforms = platforms or (host_platform(),)
        binaries = _archived(spec, _compile(spec.name, [stage / name for name in c_files], stage,
                                            platforms), platforms)
        write_zip(target, {
            **{name: ET.tostring(element, encoding="UTF-8", xml_declaration=True)
               for name, element in {"modelDescription.xml": root, **extra}.items()},
            **{name: binary.read_bytes() for name, binary in binaries.items()},
            **{f"sources/{path.name}": path.read_bytes() for path in sources}})
    return target


def native_guid(spec: NativeSpec, python_fmu: Path) -> str:
    """The GUID (FMI 3.0: instantiation token) of the native FMU `spec`,
    derived from what it is built from (stamp.content_guid): its FMI version
    and name, its twin's modelDescription.xml (the interface; its GUID is
    the twin's content's) and the name and bytes of every C source and FMI
    header it ships.

    Parameters
    ----------
    spec : the NativeSpec
    python_fmu : the twin's FMU file
    """
    with zipfile.ZipFile(python_fmu) as z:
        interface = z.read("modelDescription.xml")
    files = [*native_sources(spec), *(fmi_headers() / name for name in FMI_HEADERS[spec.fmi])]
    return content_guid(spec.fmi.encode(), spec.name.encode(), interface,
                        *(part for path in files for part in (path.name.encode(), path.read_bytes())))
