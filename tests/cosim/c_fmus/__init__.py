"""Small native FMI 2.0 co-simulation FMUs written only for the master's
tests, compiled from the C files beside this one (see fmu_core.h):

- Gain: y = k u, y depends on u;
- Integrator: x' = u by explicit Euler, x(0) = x0, no direct feedthrough;
- Split: y1 = u1 + c depends on u1 only, y2 = z with z' = u2 depends on
  nothing; SplitUndeclared is the same binary without declared
  dependencies (so every output depends on every input);
- Faulty: y = t (NaN from nan_at on); from fail_at on, the call chosen by
  fail_in (1 doStep, 2 getReal, 3 setReal) returns fail_status;
- Logic: Integer count of steps and Boolean odd (no feedthrough), Integer
  twice = 2 k and Boolean negated = not flag (direct feedthrough);
- GainDiscrete: the Gain binary with u and y declared discrete Reals;
- GainTunable: the Gain binary with k a tunable parameter;
- Stopper: y = t; the doStep that reaches end_at asks to stop (fmi2Discard
  with fmi2Terminated, fmi2LastSuccessfulTime = end_at); with answers = 0
  it does not answer those status queries (fmi2Discard, as the native
  controller); a set after it asked to stop is an fmi2Error;
- Slow: y = t, every doStep sleeps `delay` s.

A variable is (name, type, causality, start[, variability]); the default
variability is fixed for parameters, continuous for other Reals, discrete
otherwise.

FMI 3.0 FMUs (fmu3_core.h, fmi3_stubs.c; binaries/x86_64-linux), each the
maths of its FMI 2.0 namesake where it has one:

- Gain3: y = k u on Float64 arrays u, y of 3 (y depends on u); its archive
  also holds terminalsAndIcons/terminalsAndIcons.xml and
  sources/buildDescription.xml;
- Integrator3: Integrator's x' = u, x(0) = x0;
- Logic3: Logic's Int32 count, twice and Boolean odd, negated; Int32[2]
  pair = (count, twice), Boolean[2] inverted = not mask (feedthrough);
- Faulty3: y = t; on command it asks to stop at end_at
  (terminateSimulation), returns early at early_at, or from fail_at on
  returns fail_status from the call fail_in chooses (1 doStep,
  2 getFloat64, 3 setFloat64).

An FMI 3.0 variable is (name, FMI 3 type, causality, start, shape); value
references count from 1 in that order (0 is time), as the C files say.
"""
from __future__ import annotations

import atexit
import functools
import shutil
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from mgsta_cosim.fmus.toolchain import compile_shared, fmi_headers

HERE = Path(__file__).parent

# name -> (C file, [(variable, type, causality, start)], {output: inputs it depends on})
SPECS = {
    "Gain": ("gain.c", [("u", "Real", "input", 0.0), ("y", "Real", "output", None),
                        ("k", "Real", "parameter", 1.0)], {"y": ["u"]}),
    "Integrator": ("integrator.c", [("u", "Real", "input", 0.0), ("x", "Real", "output", None),
                                    ("x0", "Real", "parameter", 0.0)], {"x": []}),
    "Split": ("split.c", [("u1", "Real", "input", 0.0), ("u2", "Real", "input", 0.0),
                          ("y1", "Real", "output", None), ("y2", "Real", "output", None),
                          ("c", "Real", "parameter", 0.0)], {"y1": ["u1"], "y2": []}),
    "Faulty": ("faulty.c", [("u", "Real", "input", 0.0), ("y", "Real", "output", None),
                            ("fail_at", "Real", "parameter", 1e300),
                            ("nan_at", "Real", "parameter", 1e300),
                            ("fail_status", "Integer", "parameter", 3),
                            ("fail_in", "Integer", "parameter", 1)], {"y": []}),
}
SPECS["Logic"] = ("logic.c", [("k", "Integer", "input", 0), ("count", "Integer", "output", None),
                             ("twice", "Integer", "output", None),
                             ("flag", "Boolean", "input", False), ("odd", "Boolean", "output", None),
                             ("negated", "Boolean", "output", None)],
                  {"count": [], "twice": ["k"], "odd": [], "negated": ["flag"]})
SPECS["SplitUndeclared"] = (*SPECS["Split"][:2], None)
SPECS["GainDiscrete"] = ("gain.c", [("u", "Real", "input", 0.0, "discrete"),
                                    ("y", "Real", "output", None, "discrete"),
                                    ("k", "Real", "parameter", 1.0)], {"y": ["u"]})
SPECS["Stopper"] = ("stopper.c", [("u", "Real", "input", 0.0), ("y", "Real", "output", None),
                                  ("end_at", "Real", "parameter", 1e300),
                                  ("answers", "Integer", "parameter", 1)], {"y": []})
SPECS["GainTunable"] = ("gain.c", [("u", "Real", "input", 0.0), ("y", "Real", "output", None),
                                   ("k", "Real", "parameter", 1.0, "tunable")], {"y": ["u"]})
SPECS["Slow"] = ("slow.c", [("y", "Real", "output", None), ("delay", "Real", "parameter", 0.0)],
                 {"y": []})


def model_description(name: str, variables, dependencies) -> bytes:
    root = ET.Element("fmiModelDescription", fmiVersion="2.0", modelName=name,
                      guid=f"{{test-{name}}}", variableNamingConvention="flat",
                      numberOfEventIndicators="0")
    ET.SubElement(root, "CoSimulation", modelIdentifier=name,
                  canHandleVariableCommunicationStepSize="true")
    mv = ET.SubElement(root, "ModelVariables")
    counts = {"Real": 0, "Integer": 0, "Boolean": 0}
    index = {}
    for position, (var, type_, causality, start, *given) in enumerate(variables, start=1):
        attrs = {"name": var, "valueReference": str(counts[type_]), "causality": causality,
                 "variability": given[0] if given else "fixed" if causality == "parameter"
                 else "continuous" if type_ == "Real" else "discrete"}
        counts[type_] += 1
        index[var] = position
        if causality == "output":
            attrs["initial"] = "calculated"
        sv = ET.SubElement(mv, "ScalarVariable", **attrs)
        typed = ET.SubElement(sv, type_)
        if start is not None:
            typed.set("start", str(start).lower() if type_ == "Boolean" else repr(start))
    ms = ET.SubElement(root, "ModelStructure")
    outputs, initial = ET.SubElement(ms, "Outputs"), ET.SubElement(ms, "InitialUnknowns")
    for var, _, causality, *_ in variables:
        if causality == "output":
            node = ET.SubElement(outputs, "Unknown", index=str(index[var]))
            if dependencies is not None:
                node.set("dependencies", " ".join(str(index[d]) for d in dependencies[var]))
            ET.SubElement(initial, "Unknown", index=str(index[var]))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


SPECS3 = {
    "Gain3": ("gain3.c", [("u", "Float64", "input", 0.0, (3,)),
                          ("y", "Float64", "output", None, (3,)),
                          ("k", "Float64", "parameter", 1.0, ())], {"y": ["u"]}),
    "Integrator3": ("integrator3.c", [("u", "Float64", "input", 0.0, ()),
                                      ("x", "Float64", "output", None, ()),
                                      ("x0", "Float64", "parameter", 0.0, ())], {"x": []}),
    "Logic3": ("logic3.c", [("k", "Int32", "input", 0, ()), ("count", "Int32", "output", None, ()),
                            ("twice", "Int32", "output", None, ()),
                            ("flag", "Boolean", "input", False, ()),
                            ("odd", "Boolean", "output", None, ()),
                            ("negated", "Boolean", "output", None, ()),
                            ("pair", "Int32", "output", None, (2,)),
                            ("mask", "Boolean", "input", False, (2,)),
                            ("inverted", "Boolean", "output", None, (2,))],
               {"count": [], "twice": ["k"], "odd": [], "negated": ["flag"], "pair": ["k"],
                "inverted": ["mask"]}),
    "Faulty3": ("faulty3.c", [("u", "Float64", "input", 0.0, ()), ("y", "Float64", "output", None, ()),
                              ("fail_at", "Float64", "parameter", 1e300, ()),
                              ("end_at", "Float64", "parameter", 1e300, ()),
                              ("early_at", "Float64", "parameter", 1e300, ()),
                              ("fail_status", "Int32", "parameter", 3, ()),
                              ("fail_in", "Int32", "parameter", 1, ())], {"y": []}),
}
EXTRAS3 = {"Gain3": {"terminalsAndIcons/terminalsAndIcons.xml":
                     b'<?xml version="1.0"?><fmiTerminalsAndIcons fmiVersion="3.0"/>',
                     "sources/buildDescription.xml":
                     b'<?xml version="1.0"?><fmiBuildDescription fmiVersion="3.0">'
                     b'<BuildConfiguration modelIdentifier="Gain3"><SourceFileSet>'
                     b'<SourceFile name="gain3.c"/></SourceFileSet></BuildConfiguration>'
                     b'</fmiBuildDescription>'}}
"""Archive entries of an FMI 3.0 test FMU besides its description and binary."""


def _text(value) -> str:
    """A start value as an FMI 3.0 attribute writes it."""
    return str(value).lower() if isinstance(value, bool) else repr(value)


def model_description3(name: str, variables, dependencies) -> bytes:
    """The FMI 3.0 modelDescription.xml of test FMU `name`.

    Parameters
    ----------
    name : the model's name and identifier
    variables : (name, FMI 3 type, causality, start, shape) of each variable
    dependencies : output -> the inputs it depends on directly
    """
    root = ET.Element("fmiModelDescription", fmiVersion="3.0", modelName=name,
                      instantiationToken=f"{{test-{name}}}", variableNamingConvention="structured")
    ET.SubElement(root, "CoSimulation", modelIdentifier=name,
                  canHandleVariableCommunicationStepSize="true")
    mv = ET.SubElement(root, "ModelVariables")
    ET.SubElement(mv, "Float64", name="time", valueReference="0", causality="independent",
                  variability="continuous")
    vr = {}
    for number, (var, type_, causality, start, shape) in enumerate(variables, start=1):
        vr[var] = number
        attrs = {"name": var, "valueReference": str(number), "causality": causality,
                 "variability": "fixed" if causality == "parameter"
                 else "continuous" if type_ == "Float64" else "discrete"}
        if start is not None:
            size = shape[0] if shape else 1
            attrs["start"] = " ".join([_text(start)] * size)
        node = ET.SubElement(mv, type_, **attrs)
        for n in shape:
            ET.SubElement(node, "Dimension", start=str(n))
    ms = ET.SubElement(root, "ModelStructure")
    for var, _, causality, *_ in variables:
        if causality == "output":
            ET.SubElement(ms, "Output", valueReference=str(vr[var]),
                          dependencies=" ".join(str(vr[d]) for d in dependencies[var]))
    for var, _, causality, *_ in variables:
        if causality == "output":
            ET.SubElement(ms, "InitialUnknown", valueReference=str(vr[var]))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def build3(dest: Path) -> dict[str, Path]:
    """Compile every FMI 3.0 test FMU into `dest`; returns name -> FMU path."""
    built = {}
    for name, (source, variables, dependencies) in SPECS3.items():
        library = compile_shared([HERE / source, HERE / "fmi3_stubs.c"], dest / f"{name}.so",
                                 [fmi_headers(), HERE])
        fmu = dest / f"{name}.fmu"
        with zipfile.ZipFile(fmu, "w") as z:
            z.writestr("modelDescription.xml", model_description3(name, variables, dependencies))
            z.write(library, f"binaries/x86_64-linux/{name}.so")
            for entry, data in EXTRAS3.get(name, {}).items():
                z.writestr(entry, data)
        built[name] = fmu
    return built


def build(dest: Path) -> dict[str, Path]:
    """Compile every test FMU into `dest`; returns name -> FMU path."""
    built = {}
    for name, (source, variables, dependencies) in SPECS.items():
        library = compile_shared([HERE / source], dest / f"{name}.so", [fmi_headers(), HERE])
        fmu = dest / f"{name}.fmu"
        with zipfile.ZipFile(fmu, "w") as z:
            z.writestr("modelDescription.xml", model_description(name, variables, dependencies))
            z.write(library, f"binaries/linux64/{name}.so")
        built[name] = fmu
    return {**built, **build3(dest)}


SYSTEM_TMP = tempfile.gettempdir()
"""The temporary folder as the process starts: the FMUs are built there even
when a test has pointed tempfile at a private folder it checks."""


@functools.cache
def built_fmus() -> dict[str, Path]:
    """The test FMUs, built once per process into a temporary folder (under
    SYSTEM_TMP)."""
    folder = Path(tempfile.mkdtemp(prefix="mgsta_test_fmus_", dir=SYSTEM_TMP))
    atexit.register(shutil.rmtree, folder, True)
    return build(folder)
