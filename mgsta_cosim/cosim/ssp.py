"""SSP 1.0 system files (System Structure and Parameterization).

`read_ssp` (or the context manager `open_ssp`) turns a `.ssp` archive (or an unpacked folder) into a `System`:
its FMU components, their connections and the named parameter sets bound
to the components (ParameterBindings, from `.ssv` files or inline). What
the master cannot run is noted in `System.problems`, one line each, and
reported with the master's own checks before anything runs: missing FMUs,
nested systems, connections to the system's own connectors, linear
transformations on connections, connectors that do not match the FMU's
variables.

`write_ssp` writes a System as an archive: SystemStructure.ssd, the FMUs
under resources/, one `.ssv` per parameter set and component under
resources/<set>/<component>.ssv (ecos and our reader apply a set by name,
component by component).
"""
from __future__ import annotations

import tempfile
import zipfile
from contextlib import contextmanager
from pathlib import Path
from xml.etree import ElementTree as ET

from fmpy import read_model_description

from .errors import CoSimulationError
from .instance import value_type
from .model import Component, Connection, System

__all__ = ["read_ssp", "open_ssp", "read_ssd", "write_ssp"]

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)
FMU_TYPE = "application/x-fmu-sharedlibrary"
TYPES = ("Real", "Integer", "Boolean", "String")


def _q(tag: str) -> str:
    prefix, name = tag.split(":")
    return f"{{{NS[prefix]}}}{name}"


@contextmanager
def open_ssp(path: Path | str):
    """Yield the System of the SSP archive or folder at `path`; an archive
    is unpacked into a temporary folder, removed on leaving the block."""
    system = read_ssp(path)
    try:
        yield system
    finally:
        if system.unpacked is not None:
            system.unpacked.cleanup()


def read_ssp(path: Path | str) -> System:
    """The System of the SSP archive or unpacked folder at `path`.

    An archive is unpacked into a temporary folder that lives as long as
    the returned System (its `unpacked` attribute); the FMU paths point
    into it. Raises CoSimulationError for a missing or unreadable file.
    """
    path = Path(path)
    if path.is_dir():
        return read_ssd(path)
    if not path.is_file():
        raise CoSimulationError(f"system file not found: {path}")
    if not zipfile.is_zipfile(path):
        raise CoSimulationError(f"{path}: not an SSP archive (zip)")
    unpacked = tempfile.TemporaryDirectory(prefix="mgsta_ssp_")
    try:
        with zipfile.ZipFile(path) as z:
            z.extractall(unpacked.name)
        system = read_ssd(Path(unpacked.name), label=path.name)
    except BaseException:
        unpacked.cleanup()
        raise
    system.unpacked = unpacked
    return system


def _parse(file: Path, label: str) -> ET.Element:
    if not file.is_file():
        raise CoSimulationError(f"{label}: {file.name} not found")
    try:
        return ET.parse(file).getroot()
    except ET.ParseError as exc:
        raise CoSimulationError(f"{label}: {file.name} is not valid XML ({exc})") from None


def _value(node: ET.Element, context: str):
    """The typed value of an ssv:Parameter."""
    for kind in TYPES:
        typed = node.find(f"ssv:{kind}", NS)
        if typed is not None:
            text = typed.get("value")
            try:
                if kind == "Real":
                    return float(text)
                if kind == "Integer":
                    return int(text)
                if kind == "Boolean":
                    if text not in ("true", "false", "1", "0"):
                        raise ValueError(text)
                    return text in ("true", "1")
                return text or ""
            except (TypeError, ValueError):
                raise CoSimulationError(f"{context}: '{text}' is not a valid {kind}") from None
    raise CoSimulationError(f"{context}: no Real, Integer, Boolean or String value")


def _parameter_set(node: ET.Element, prefix: str, context: str) -> tuple[str, dict]:
    if node is None or node.tag != _q("ssv:ParameterSet"):
        raise CoSimulationError(f"{context}: no ssv:ParameterSet")
    values = {}
    for p in node.iterfind("ssv:Parameters/ssv:Parameter", NS):
        name = p.get("name", "")
        if prefix:
            if not name.startswith(prefix):
                raise CoSimulationError(f"{context}: parameter '{name}' lacks the prefix '{prefix}'")
            name = name[len(prefix):]
        values[name] = _value(p, f"{context}: parameter '{name}'")
    return node.get("name", ""), values


def _bindings(comp: ET.Element, root: Path, context: str) -> dict[str, dict]:
    sets: dict[str, dict] = {}
    for binding in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        inline = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
        source = binding.get("source")
        if inline is None and not source:
            raise CoSimulationError(f"{context}: a ParameterBinding has neither source nor values")
        node = inline if inline is not None else _parse(root / source, context)
        name, values = _parameter_set(node, binding.get("prefix", ""), f"{context} ({source or 'inline'})")
        sets.setdefault(name, {}).update(values)
    return sets


def _connectors(comp: ET.Element) -> dict[str, tuple[str, str]]:
    """Connector name -> (kind, type)."""
    found = {}
    for c in comp.iterfind("ssd:Connectors/ssd:Connector", NS):
        kind = next((t for t in TYPES if c.find(f"ssc:{t}", NS) is not None), None)
        if kind is None and c.find("ssc:Enumeration", NS) is not None:
            kind = "Integer"
        found[c.get("name", "")] = (c.get("kind", ""), kind)
    return found


def _check_connectors(name: str, fmu: Path, connectors: dict, problems: list) -> None:
    """Connectors declared in the SSD must match the FMU's variables."""
    variables = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
    for cname, (kind, type_) in connectors.items():
        var = variables.get(cname)
        if var is None:
            problems.append(f"{name}: connector '{cname}' is no variable of {fmu.name}")
            continue
        var_type = value_type(var)
        if kind and kind != var.causality:
            problems.append(f"{name}.{cname}: connector kind {kind}, but the FMU variable "
                            f"is {var.causality}")
        if type_ and type_ != var_type:
            problems.append(f"{name}.{cname}: connector type {type_}, but the FMU variable "
                            f"is {var_type}")


def read_ssd(folder: Path, label: str | None = None) -> System:
    """Read SystemStructure.ssd (and its .ssv files) in `folder`, an
    unpacked SSP; `label` names the file in messages (default: the folder)."""
    label = label or folder.name
    root = _parse(folder / "SystemStructure.ssd", label)
    if root.tag != _q("ssd:SystemStructureDescription"):
        raise CoSimulationError(f"{label}: SystemStructure.ssd is no ssd:SystemStructureDescription")
    if root.get("version") != "1.0":
        raise CoSimulationError(f"{label}: SSP version {root.get('version')!r} is not supported (1.0 is)")
    system = root.find("ssd:System", NS)
    if system is None:
        raise CoSimulationError(f"{label}: no ssd:System")
    problems: list[str] = []
    components, parameter_sets = [], {}
    elements = system.find("ssd:Elements", NS)
    for element in (list(elements) if elements is not None else []):
        name = element.get("name", "")
        if element.tag != _q("ssd:Component"):
            problems.append(f"{label}: element '{name}' is a {element.tag.split('}')[-1]}; "
                            f"only FMU components are supported")
            continue
        if element.get("type", FMU_TYPE) != FMU_TYPE:
            problems.append(f"{label}: component '{name}' is of type {element.get('type')}, not an FMU")
            continue
        source = element.get("source", "")
        fmu = folder / source
        if not source or not fmu.is_file():
            problems.append(f"{name}: FMU file not found: {source or '(no source)'}")
            fmu = None  # reported: the master skips it
        else:
            _check_connectors(name, fmu, _connectors(element), problems)
        for set_name, values in _bindings(element, folder, f"{label}: {name}").items():
            parameter_sets.setdefault(set_name, {}).update(
                {f"{name}.{var}": value for var, value in values.items()})
        components.append(Component(name, fmu))
    connections = []
    for c in system.iterfind("ssd:Connections/ssd:Connection", NS):
        start, end = c.get("startElement"), c.get("endElement")
        text = f"{start}.{c.get('startConnector')} -> {end}.{c.get('endConnector')}"
        if not start or not end:
            problems.append(f"{label}: connection {text} uses the system's own connectors; "
                            f"drive unconnected inputs with an input table instead")
        elif c.find("ssc:LinearTransformation", NS) is not None or len(c):
            problems.append(f"{label}: connection {text} has a transformation, not supported")
        else:
            connections.append(Connection(f"{start}.{c.get('startConnector')}",
                                          f"{end}.{c.get('endConnector')}"))
    experiment = root.find("ssd:DefaultExperiment", NS)
    start_time = float(experiment.get("startTime", 0.0)) if experiment is not None else 0.0
    stop = experiment.get("stopTime") if experiment is not None else None
    return System(system.get("name", label), components, connections, parameter_sets,
                  start_time, float(stop) if stop is not None else None, problems)


def _typed(parent: ET.Element, ns: str, type_: str, value=None) -> ET.Element:
    node = ET.SubElement(parent, _q(f"{ns}:{type_}"))
    if value is not None:
        node.set("value", ("true" if value else "false") if type_ == "Boolean" else repr(value)
                 if type_ == "Real" else str(value))
    return node


def _ssv(set_name: str, values: dict, types: dict) -> bytes:
    root = ET.Element(_q("ssv:ParameterSet"), version="1.0", name=set_name)
    params = ET.SubElement(root, _q("ssv:Parameters"))
    for name, value in values.items():
        p = ET.SubElement(params, _q("ssv:Parameter"), name=name)
        kind = types[name]
        _typed(p, "ssv", kind, float(value) if kind == "Real" else
               int(value) if kind == "Integer" else value)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def write_ssp(system: System, path: Path | str) -> Path:
    """Write `system` as an SSP 1.0 archive at `path` (FMUs included).
    Returns the path written."""
    path = Path(path)
    root = ET.Element(_q("ssd:SystemStructureDescription"), version="1.0", name=system.name)
    sys_node = ET.SubElement(root, _q("ssd:System"), name=system.name)
    elements = ET.SubElement(sys_node, _q("ssd:Elements"))
    files: dict[str, bytes] = {}
    for comp in system.components:
        fmu = Path(comp.fmu)
        md = read_model_description(str(fmu))
        types = {v.name: value_type(v) for v in md.modelVariables}
        source = f"resources/{fmu.name}"
        files[source] = fmu.read_bytes()
        node = ET.SubElement(elements, _q("ssd:Component"), name=comp.name, type=FMU_TYPE,
                             source=source)
        connectors = ET.SubElement(node, _q("ssd:Connectors"))
        for v in md.modelVariables:
            if v.causality in ("input", "output") and types[v.name] in TYPES:
                _typed(ET.SubElement(connectors, _q("ssd:Connector"), name=v.name,
                                     kind=v.causality), "ssc", types[v.name])
        bindings = ET.SubElement(node, _q("ssd:ParameterBindings"))
        for set_name, values in system.parameter_sets.items():
            mine = {q.partition(".")[2]: value for q, value in values.items()
                    if q.partition(".")[0] == comp.name}
            if mine:
                ssv = f"resources/{set_name}/{comp.name}.ssv"
                files[ssv] = _ssv(set_name, mine, types)
                ET.SubElement(bindings, _q("ssd:ParameterBinding"), source=ssv)
        if not len(bindings):
            node.remove(bindings)
    connections = ET.SubElement(sys_node, _q("ssd:Connections"))
    for c in system.connections:
        (a, y), (b, u) = c.source.split(".", 1), c.target.split(".", 1)
        ET.SubElement(connections, _q("ssd:Connection"), startElement=a, startConnector=y,
                      endElement=b, endConnector=u)
    experiment = {"startTime": repr(float(system.start_time))}
    if system.stop_time is not None:
        experiment["stopTime"] = repr(float(system.stop_time))
    ET.SubElement(root, _q("ssd:DefaultExperiment"), **experiment)
    ET.indent(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ET.tostring(root, encoding="UTF-8", xml_declaration=True))
        for name, data in files.items():
            z.writestr(name, data)
    return path
