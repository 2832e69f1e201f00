"""SSP 1.0 system files (System Structure and Parameterization).

`read_ssp` (or the context manager `open_ssp`) turns a `.ssp` archive (or an unpacked folder) into a `System`:
its FMU components, their connections and the named parameter sets bound
to the components (ParameterBindings, from `.ssv` files or inline). What
the master cannot run is noted in `System.problems`, one line each, and
reported with the master's own checks before anything runs: missing,
unloadable or outside FMUs, nested systems, connections to the system's own
connectors, transformations on connections, connectors that do not match
the FMU's variables. What it reads but does not apply (units,
ParameterMappings) is a warning.

The file is not trusted: every source must lie inside the archive (or the
folder); of an archive only the .ssd and the files it references are
unpacked, and only if the archive's declared uncompressed size is within
`max_unpacked_size`. Values are read by their XML Schema grammar
(xs:double, xs:int; an ssv:Enumeration value is read like an Integer).

Parameter sets are SSP 1.0 variants (SSP 1.0 section 3: an archive may
hold several .ssd files, SystemStructure.ssd the default one): every
`<name>.ssd` in the archive's root besides SystemStructure.ssd is the
variant `name`. Within one .ssd, all ParameterBindings of a component
apply, in document order, later ones winning (section 5), so a variant
is one parameter set: named by its file's stem, the default one by the
common name of its ssv:ParameterSets (else "SystemStructure"). A variant
must have the default's components and connections (else it is left
out, with a warning). An archive of the older kind, whose one .ssd binds
several differently named sets to a component (ecos reads those as named
alternatives, a conforming tool applies them all), is read the old way,
a set per name, with a warning saying so.

`write_ssp` writes a System as an archive: SystemStructure.ssd binding
the first parameter set, one `<set>.ssd` variant per further set (one
ParameterBinding per component), the FMUs under resources/ and one
`.ssv` per set and component under resources/<set>/<component>.ssv; with
a `step`, each .ssd carries the OSP fixed-step annotation (libcosim then
runs it without a step argument).

A component's rate (`Component.rate`: it steps every n-th communication
point) is an annotation of ours on its ssd:Component, which other tools
ignore (SSP 1.0 ssc:TAnnotations: an ssc:Annotation names its type and
holds one element of any namespace, validated lax; a tool skips the types
it does not know)::

    <ssd:Annotations>
      <ssc:Annotation type="org.mgsta-cosim.rate">
        <mc:Rate every="10"/>
      </ssc:Annotation>
    </ssd:Annotations>

(mc: RATE_NAMESPACE). `write_ssp` writes it for a rate other than 1;
`read_ssp` reads it into Component.rate, a bad one (not an xs:int >= 1, no
mc:Rate, twice) being one line in System.problems. A variant .ssd whose
rates differ from the default's is left out, with a warning.
"""
from __future__ import annotations

import numbers
import posixpath
import re
import shutil
import tempfile
import warnings
import zipfile
import zlib
from collections import Counter
from contextlib import contextmanager
from pathlib import Path
from xml.etree import ElementTree as ET

from fmpy import read_model_description

from .archive import write_zip
from .errors import CoSimulationError, shown
from .instance import flat_variables, one_line, read_description, value_type
from .model import Component, Connection, System
from .names import instance_of, split_name
from .options import MAX_UNPACKED_SIZE
from .values import parse_double, parse_int

__all__ = ["read_ssp", "open_ssp", "read_ssd", "write_ssp"]

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
      "mc": "urn:mgsta-cosim:ssp:annotations"}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)
FMU_TYPE = "application/x-fmu-sharedlibrary"
TYPES = ("Real", "Integer", "Boolean", "String")
SSD = "SystemStructure.ssd"
OSP_ANNOTATION = "com.opensimulationplatform"
RATE_ANNOTATION = "org.mgsta-cosim.rate"
"""The ssc:Annotation type of a component's rate (see the module's docstring)."""
RATE_NAMESPACE = NS["mc"]
"""The namespace of its mc:Rate element."""
_SCHEME = re.compile(r"[A-Za-z][A-Za-z0-9+.-]*:")


def _q(tag: str) -> str:
    prefix, name = tag.split(":")
    return f"{{{NS[prefix]}}}{name}"


@contextmanager
def open_ssp(path: Path | str, max_unpacked_size: int = MAX_UNPACKED_SIZE):
    """Yield the System of the SSP archive or folder at `path`.

    An archive is unpacked into a temporary folder, removed on leaving the block.

    Parameters
    ----------
    path : the SSP archive or folder
    max_unpacked_size : as in read_ssp
    """
    system = read_ssp(path, max_unpacked_size)
    try:
        yield system
    finally:
        if system.unpacked is not None:
            system.unpacked.cleanup()


def read_ssp(path: Path | str, max_unpacked_size: int = MAX_UNPACKED_SIZE) -> System:
    """The System of the SSP archive or unpacked folder at `path`.

    Of an archive, SystemStructure.ssd and the files it references are
    unpacked into a temporary folder that lives as long as the returned
    System (its `unpacked` attribute); the FMU paths point into it.

    Parameters
    ----------
    path : the SSP archive or unpacked folder
    max_unpacked_size : bytes; an archive whose entries declare more
        uncompressed in all is refused

    Raises
    ------
    CoSimulationError
        (one line) for a missing, unreadable or refused file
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
        _unpack(path, Path(unpacked.name), max_unpacked_size)
        system = read_ssd(Path(unpacked.name), label=path.name)
    except BaseException:
        unpacked.cleanup()
        raise
    system.unpacked = unpacked
    return system


def _unpack(archive: Path, folder: Path, limit: int) -> None:
    """Unpack SystemStructure.ssd of `archive` and the files it references (inside the archive).

    Parameters
    ----------
    archive : the SSP archive
    folder : where to unpack
    limit : bytes of declared uncompressed size

    Raises
    ------
    CoSimulationError
        for an archive of more than `limit` bytes declared uncompressed size
    """
    try:
        with zipfile.ZipFile(archive) as z:
            entries = _entries(z, archive.name, limit)
            if SSD not in entries:
                raise CoSimulationError(f"{archive.name}: {SSD} not found")
            wanted: set[str] = set()
            for ssd in [SSD] + _variant_files(entries):
                _extract(z, entries[ssd], folder / ssd, archive.name)
                try:
                    wanted.update(_references(_parse(folder / ssd, archive.name), folder))
                except CoSimulationError:
                    if ssd == SSD:
                        raise  # a broken variant: read_ssd leaves it out, with a warning
            for name in sorted(wanted & set(entries)):
                _extract(z, entries[name], folder / name, archive.name)
    except CoSimulationError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, ValueError, RuntimeError) as exc:
        raise CoSimulationError(f"{archive.name}: a damaged zip archive ({one_line(exc)})") from None


def _entries(z: zipfile.ZipFile, label: str, limit: int) -> dict[str, zipfile.ZipInfo]:
    """The file entries of the open archive `z` by normalized name, once checked.

    Checked: no name twice, no name both a file and a folder (a.fmu and
    a.fmu/x), at most `limit` bytes declared uncompressed in all.

    Parameters
    ----------
    z : the open archive
    label : names the archive in the one-line CoSimulationError
    limit : bytes
    """
    infos = z.infolist()
    names = Counter(posixpath.normpath(i.filename) for i in infos)
    twice = sorted(name for name, count in names.items() if count > 1)
    if twice:
        raise CoSimulationError(f"{label}: the archive holds {twice[0]} more than once")
    files = {posixpath.normpath(i.filename) for i in infos if not i.is_dir()}
    folders = {parent for name in files for parent in _parents(name)}
    both = sorted(files & folders)
    if both:
        raise CoSimulationError(f"{label}: the archive holds {both[0]} both as a file and as a "
                                f"folder")
    size = sum(info.file_size for info in infos)
    if size > limit:
        raise CoSimulationError(f"{label}: the archive would unpack to {size} bytes, "
                                f"more than the limit of {limit} bytes")
    return {posixpath.normpath(i.filename): i for i in infos if not i.is_dir()}


def _variant_files(names) -> list[str]:
    """The variant .ssd files among the archive or folder names `names`: those
    in the root, SystemStructure.ssd left out, sorted by variant name."""
    return sorted((n for n in names if n.endswith(".ssd") and "/" not in n and n != SSD),
                  key=lambda n: n[:-len(".ssd")])


def _parents(name: str):
    """The folders the archive name `name` lies in (a/b/c: a/b, a)."""
    parent = posixpath.dirname(name)
    while parent not in ("", name):
        yield parent
        name, parent = parent, posixpath.dirname(parent)


def _extract(z: zipfile.ZipFile, info: zipfile.ZipInfo, target: Path, label: str) -> None:
    """Write entry `info` of the open archive `z` to `target`.

    Parameters
    ----------
    z : the open archive
    info : the entry
    target : a path built from a contained, normalized name; never the entry's own name
    label : names the archive in the one line of a failed write (a full disk)
    """
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with z.open(info) as source, open(target, "wb") as sink:
            shutil.copyfileobj(source, sink)
    except OSError as exc:
        raise CoSimulationError(f"{label}: cannot unpack {posixpath.normpath(info.filename)} "
                                f"into a temporary folder ({exc.strerror or one_line(exc)})") from None


def _references(root: ET.Element, folder: Path) -> list[str]:
    """The normalized names, relative to `folder`, of the files the SSD
    references that lie inside it.

    Those are component sources and ParameterBinding sources.

    Parameters
    ----------
    root : the SSD's root element
    folder : the unpacked SSP
    """
    sources = [element.get("source", "") for element in root.iter(_q("ssd:Component"))]
    sources += [b.get("source", "") for b in root.iter(_q("ssd:ParameterBinding"))]
    return [str(inside.relative_to(folder.resolve())) for inside in
            (_inside(folder, source) for source in sources if source) if inside is not None]


def _inside(folder: Path, source: str) -> Path | None:
    """The resolved path of the relative reference `source` in `folder`, or None if it lies outside.

    Outside: absolute, a URI scheme or drive, a `..` or a symbolic link that
    leaves the folder. Decided from the name and `folder` alone, so the answer
    says nothing about files outside.

    Parameters
    ----------
    folder : the unpacked SSP
    source : the reference
    """
    if _SCHEME.match(source) or source.startswith("/") or "\\" in source:
        return None
    normal = posixpath.normpath(source)
    if normal == ".." or normal.startswith("../"):
        return None
    base = folder.resolve()
    resolved = (base / normal).resolve()
    return resolved if resolved.is_relative_to(base) else None


def _parse(file: Path, label: str) -> ET.Element:
    """The root element of the XML file `file`.

    Parameters
    ----------
    file : the XML file
    label : names the SSP in the one-line CoSimulationError (not found, not valid XML)
    """
    if not file.is_file():
        raise CoSimulationError(f"{label}: {file.name} not found")
    try:
        return ET.parse(file).getroot()
    except (ET.ParseError, LookupError, ValueError) as exc:  # LookupError: unknown encoding
        raise CoSimulationError(f"{label}: {file.name} is not valid XML ({one_line(exc)})") from None


def _value(node: ET.Element, context: str):
    """The typed value of an ssv:Parameter (xs:double, xs:int; an
    ssv:Enumeration value is read like an Integer).

    Parameters
    ----------
    node : the ssv:Parameter element
    context : starts the one-line CoSimulationError for a bad value
    """
    for kind in TYPES + ("Enumeration",):
        typed = node.find(f"ssv:{kind}", NS)
        if typed is not None:
            text = typed.get("value")
            try:
                if kind == "Real":
                    return parse_double(text)
                if kind in ("Integer", "Enumeration"):
                    return parse_int(text)
                if kind == "Boolean":
                    if text not in ("true", "false", "1", "0"):
                        raise ValueError(text)
                    return text in ("true", "1")
                return text or ""
            except (TypeError, ValueError):
                what = ("an Integer (a whole number in [-2147483648, 2147483647])"
                        if kind in ("Integer", "Enumeration") else f"a valid {kind}")
                raise CoSimulationError(f"{context}: '{shown(text)}' is not {what}") from None
    raise CoSimulationError(f"{context}: no Real, Integer, Enumeration, Boolean or String value")


def _parameter_set(node: ET.Element, prefix: str, context: str) -> tuple[str, dict]:
    """(name, values) of the ssv:ParameterSet `node`, the prefix removed from each name.

    Units are ignored, with a warning.

    Parameters
    ----------
    node : the ssv:ParameterSet element
    prefix : the ParameterBinding's prefix every name must start with, or ""
    context : starts the one-line CoSimulationError
    """
    if node is None or node.tag != _q("ssv:ParameterSet"):
        raise CoSimulationError(f"{context}: no ssv:ParameterSet")
    if _has_units(node):
        warnings.warn(f"{context}: units are not supported (ignored): the values are used as "
                      f"written, without conversion", stacklevel=2)
    values = {}
    for p in node.iterfind("ssv:Parameters/ssv:Parameter", NS):
        name = p.get("name", "")
        if prefix:
            if not name.startswith(prefix):
                raise CoSimulationError(f"{context}: parameter '{shown(name)}' lacks the prefix "
                                        f"'{shown(prefix)}'")
            name = name[len(prefix):]
        values[name] = _value(p, f"{context}: parameter '{shown(name)}'")
    return node.get("name", ""), values


def _has_units(node: ET.Element) -> bool:
    """Whether `node` (an SSD or a ParameterSet) declares units or gives a
    value or connector a unit."""
    return (any(e.tag in (_q("ssd:Units"), _q("ssv:Units")) for e in node.iter())
            or any(e.get("unit") for e in node.iter()))


def _bindings(comp: ET.Element, root: Path, context: str) -> list[tuple[str, dict]]:
    """The ParameterBindings of the SSD component `comp`, in document order:
    (ssv:ParameterSet name, variable -> value) each.

    Parameters
    ----------
    comp : the ssd:Component element
    root : the unpacked SSP, where .ssv sources lie
    context : starts the one-line CoSimulationError
    """
    sets: list[tuple[str, dict]] = []
    for binding in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        inline = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
        source = binding.get("source")
        if inline is None and not source:
            raise CoSimulationError(f"{context}: a ParameterBinding has neither source nor values")
        if binding.find("ssd:ParameterMapping", NS) is not None:
            warnings.warn(f"{context} ({source or 'inline'}): ssd:ParameterMapping is not "
                          f"supported (ignored): the values are applied by their own names",
                          stacklevel=2)
        if inline is not None:
            node = inline
        elif _inside(root, source) is None:
            raise CoSimulationError(f"{context}: parameter file '{shown(source)}' is not a path inside "
                                    f"the SSP: refused")
        else:
            node = _parse(root / source, context)
        name, values = _parameter_set(node, binding.get("prefix", ""), f"{context} ({source or 'inline'})")
        sets.append((name, values))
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


def _check_connectors(name: str, md, fmu: Path, connectors: dict, problems: list) -> None:
    """Connectors declared in the SSD must match the variables of the FMU `fmu`.

    Parameters
    ----------
    name : the component's name
    md : the FMU's model description
    fmu : the FMU file
    connectors : connector name -> (kind, type)
    problems : where a mismatch is noted
    """
    variables = {v.name: v for v in flat_variables(md)}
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


def _component_fmu(element: ET.Element, folder: Path, problems: list) -> Path | None:
    """The FMU file of the SSD component `element` in `folder`, checked
    (loadable, connectors matching).

    Parameters
    ----------
    element : the ssd:Component element
    folder : the unpacked SSP
    problems : where the reason goes when it returns None
    """
    name, source = element.get("name", ""), element.get("source", "")
    fmu = _inside(folder, source) if source else None
    if source and fmu is None:
        problems.append(f"{name}: FMU source '{source}' is not a path inside the SSP: refused")
        return None
    if fmu is None or not fmu.is_file():
        problems.append(f"{name}: FMU file not found: {source or '(no source)'}")
        return None
    try:
        md = read_description(fmu)
    except CoSimulationError as exc:
        problems.append(f"{name}: cannot load {Path(source).name}: {exc}")
        return None
    _check_connectors(name, md, fmu, _connectors(element), problems)
    return fmu


def _connections(system: ET.Element, label: str, problems: list) -> list[Connection]:
    """The Connections of the SSD `system` element the master can run; the
    others are noted in `problems`.

    Parameters
    ----------
    system : the ssd:System element
    label : names the SSP in the problems
    problems : where the others are noted
    """
    connections = []
    system_name = system.get("name", label)
    for c in system.iterfind("ssd:Connections/ssd:Connection", NS):
        start, end = c.get("startElement"), c.get("endElement")
        text = (f"{start or system_name}.{c.get('startConnector')} -> "
                f"{end or system_name}.{c.get('endConnector')}")
        if not start or not end:
            problems.append(f"{label}: connection {text} uses the connectors of the system "
                            f"{system_name} itself; drive unconnected inputs with an input "
                            f"table instead")
        elif any(child.tag.endswith("Transformation") for child in c):
            problems.append(f"{label}: connection {text} has a transformation, not supported")
        else:  # ssd:ConnectionGeometry, ssc:Annotations: valid, nothing to run
            connections.append(Connection(f"{start}.{c.get('startConnector')}",
                                          f"{end}.{c.get('endConnector')}"))
    return connections


def _experiment(root: ET.Element, label: str) -> tuple[float, float | None]:
    """Start and stop time (s; stop None if absent) of the SSD's DefaultExperiment.

    Parameters
    ----------
    root : the SSD's root element
    label : names the SSP in the one-line CoSimulationError
    """
    experiment = root.find("ssd:DefaultExperiment", NS)
    times = []
    for attribute, default in (("startTime", "0"), ("stopTime", None)):
        text = experiment.get(attribute, default) if experiment is not None else default
        try:
            times.append(None if text is None else parse_double(text))
        except ValueError:
            raise CoSimulationError(f"{label}: DefaultExperiment {attribute} '{shown(text)}' is not a "
                                    f"number") from None
    return times[0], times[1]


def read_ssd(folder: Path, label: str | None = None) -> System:
    """Read SystemStructure.ssd, its variants (the folder's other .ssd files)
    and their .ssv files in `folder`, an unpacked SSP.

    Parameters
    ----------
    folder : the unpacked SSP
    label : names the file in messages, default the folder
    """
    label = label or folder.name
    default = _read_structure(folder, SSD, label)
    name, components, connections, start_time, stop_time, problems, bindings, _ = default
    parameter_sets = _default_sets(bindings, label)
    for file in _variant_files(p.name for p in folder.iterdir() if p.is_file()):
        variant = file[:-len(".ssd")]
        try:
            other = _read_structure(folder, file, label, check_fmus=False)
        except CoSimulationError as exc:
            warnings.warn(f"{exc}: variant '{variant}' left out", stacklevel=2)
            continue
        if other[7] != default[7] or other[2] != connections or other[5]:
            warnings.warn(f"{label}: variant {file} has other components or connections than "
                          f"{SSD} (not supported): left out", stacklevel=2)
            continue
        if [c.rate for c in other[1]] != [c.rate for c in components]:
            warnings.warn(f"{label}: variant {file} has other component rates than {SSD} "
                          f"(not supported): left out", stacklevel=2)
            continue
        values: dict = {}
        for comp, sets in other[6]:
            for _, bound in sets:  # all bindings apply, later ones winning (SSP 1.0 section 5)
                values.update({f"{comp}.{var}": value for var, value in bound.items()})
        parameter_sets[variant] = values
    return System(name, components, connections, parameter_sets, start_time, stop_time, problems)


def _default_sets(bindings: list, label: str) -> dict[str, dict]:
    """The parameter sets of the default .ssd's `bindings` ((component,
    [(set name, values)]) each): one, all bindings applied in order, named by
    their common set name; several, one per name, when a component binds
    differently named sets (the older archives; with a warning).

    Parameters
    ----------
    bindings : per component, its bindings in document order
    label : names the SSP in the warning
    """
    names = list(dict.fromkeys(n for _, sets in bindings for n, _ in sets))
    alternatives = any(len({n for n, _ in sets}) > 1 for _, sets in bindings)
    if alternatives:
        warnings.warn(f"{label}: {SSD} binds several named parameter sets ({', '.join(names)}) "
                      f"to one component: read as named alternatives (as ecos does); SSP 1.0 "
                      f"applies them all, later ones winning: write one .ssd variant per set "
                      f"instead (mgsta-cosim build does)", stacklevel=3)
    sets: dict[str, dict] = {}
    single = names[0] if len(names) == 1 else "SystemStructure"
    for comp, comp_sets in bindings:
        for set_name, values in comp_sets:
            sets.setdefault(set_name if alternatives else single, {}).update(
                {f"{comp}.{var}": value for var, value in values.items()})
    return sets


def _read_structure(folder: Path, file: str, label: str, check_fmus: bool = True) -> tuple:
    """The content of the .ssd `file` in `folder`: (system name, components,
    connections, start time, stop time, problems, bindings, sources), bindings
    [(component, [(set name, values)])], sources [(component, FMU source)].

    Parameters
    ----------
    folder : the unpacked SSP
    file : the .ssd's name in it
    label : names the SSP in messages
    check_fmus : load each FMU's model description and check its connectors
        (False for a variant, whose FMUs the default's check covers)
    """
    root = _parse(folder / file, label)
    if root.tag != _q("ssd:SystemStructureDescription"):
        raise CoSimulationError(f"{label}: {file} is no ssd:SystemStructureDescription")
    if root.get("version") != "1.0":
        raise CoSimulationError(f"{label}: SSP version {root.get('version')!r} is not supported (1.0 is)")
    system = root.find("ssd:System", NS)
    if system is None:
        raise CoSimulationError(f"{label}: no ssd:System")
    if _has_units(root):
        warnings.warn(f"{label}: units are not supported (ignored): values and connections are "
                      f"used as written, without conversion", stacklevel=3)
    problems: list[str] = []
    components, bindings, sources = [], [], []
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
        if check_fmus:
            fmu = _component_fmu(element, folder, problems)  # None: reported, the master skips it
        else:
            fmu = _inside(folder, element.get("source", ""))
        bindings.append((name, _bindings(element, folder, f"{label}: {shown(name)}")))
        sources.append((name, element.get("source", "")))
        components.append(Component(name, fmu, rate=_rate(element, f"{label}: {shown(name)}",
                                                          problems)))
    connections = _connections(system, label, problems)
    start_time, stop_time = _experiment(root, label)
    return (system.get("name", label), components, connections, start_time, stop_time,
            problems, bindings, sources)


def _rate(component: ET.Element, context: str, problems: list) -> int:
    """The rate of an ssd:Component: its RATE_ANNOTATION's mc:Rate `every`,
    1 without one; a bad one is noted in `problems` (and read as 1).

    Parameters
    ----------
    component : the ssd:Component element
    context : starts the line noted
    problems : where a bad annotation is noted
    """
    found = [a for a in component.findall("ssd:Annotations/ssc:Annotation", NS)
             if a.get("type") == RATE_ANNOTATION]
    if not found:
        return 1
    rates = found[0].findall("mc:Rate", NS)
    if len(found) > 1 or len(rates) != 1:
        problems.append(f"{context}: {'several' if len(found) > 1 else 'an'} annotation(s) of "
                        f"type {RATE_ANNOTATION} need(s) to be one holding one mc:Rate "
                        f"(xmlns:mc=\"{RATE_NAMESPACE}\")")
        return 1
    text = rates[0].get("every")
    try:
        rate = parse_int(text)
    except ValueError:
        rate = 0
    if rate < 1:
        problems.append(f"{context}: rate every='{shown(text)}' is not a whole number >= 1 "
                        f"(it steps every n-th communication point)")
        return 1
    return rate


def _typed(parent: ET.Element, ns: str, type_: str, value=None) -> ET.Element:
    """A typed child element (ssc:Real, ssv:Integer, ...) of `parent`, with `value` if given.

    Parameters
    ----------
    parent : the parent element
    ns : "ssc" or "ssv"
    type_ : "Real", "Integer", "Boolean" or "String"
    value : the value, or None
    """
    node = ET.SubElement(parent, _q(f"{ns}:{type_}"))
    if value is not None:
        node.set("value", ("true" if value else "false") if type_ == "Boolean" else repr(value)
                 if type_ == "Real" else str(value))
    return node


def _ssv(set_name: str, values: dict, types: dict) -> bytes:
    """The .ssv file of a parameter set, as bytes.

    Parameters
    ----------
    set_name : the set's name
    values : variable -> value
    types : variable -> its type
    """
    root = ET.Element(_q("ssv:ParameterSet"), version="1.0", name=set_name)
    params = ET.SubElement(root, _q("ssv:Parameters"))
    for name, value in values.items():
        p = ET.SubElement(params, _q("ssv:Parameter"), name=name)
        kind = types[name]
        _typed(p, "ssv", kind, float(value) if kind == "Real" else
               int(value) if kind == "Integer" else value)
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def write_ssp(system: System, path: Path | str, step: float | None = None) -> Path:
    """Write `system` as an SSP 1.0 archive at `path` (FMUs included).

    SystemStructure.ssd binds the first parameter set, each further set is
    the variant `<set>.ssd` (the same system, binding that set alone).

    Parameters
    ----------
    system : the System
    path : the archive written
    step : s; if given, the OSP fixed-step annotation (libcosim's step) in
        each .ssd's DefaultExperiment

    Returns
    -------
    the path written

    Raises
    ------
    CoSimulationError
        (one line) for a parameter set that cannot name a variant or a
        component rate that is not a whole number >= 1
    """
    path = Path(path)
    for comp in system.components:
        if isinstance(comp.rate, bool) or not isinstance(comp.rate, numbers.Integral) or comp.rate < 1:
            raise CoSimulationError(f"{system.name}: the rate of {shown(comp.name)} must be a "
                                    f"whole number >= 1, got {comp.rate!r}")
    files: dict[str, bytes] = {}
    types: dict[str, dict] = {}
    for comp in system.components:
        fmu = Path(comp.fmu)
        files[f"resources/{fmu.name}"] = fmu.read_bytes()
        types[comp.name] = read_model_description(str(fmu))
    sets = list(system.parameter_sets.items()) or [(None, {})]
    documents = {}
    for index, (set_name, values) in enumerate(sets):
        if index and (not set_name or not re.fullmatch(r"[A-Za-z0-9_.+-]+", set_name)
                      or set_name in ("SystemStructure",) or set_name.startswith(".")):
            raise CoSimulationError(f"{system.name}: parameter set '{shown(set_name)}' cannot name "
                                    f"an .ssd variant (letters, digits, _ . + - only)")
        ssd = SSD if index == 0 else f"{set_name}.ssd"
        documents[ssd] = _ssd(system, types, set_name, values, files, step)
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_zip(path, {**documents, **files})


def _ssd(system: System, descriptions: dict, set_name: str | None, values: dict, files: dict,
         step: float | None) -> bytes:
    """One .ssd of `system` binding the parameter set `set_name` (its .ssv files go into `files`).

    Parameters
    ----------
    system : the System
    descriptions : component name -> its FMU's model description
    set_name : the set's name, None for none
    values : the set's "instance.variable" -> value
    files : archive name -> bytes, where the .ssv files are added
    step : s, the OSP fixed-step annotation's, or None for none
    """
    root = ET.Element(_q("ssd:SystemStructureDescription"), version="1.0",
                      name=set_name or system.name)
    sys_node = ET.SubElement(root, _q("ssd:System"), name=system.name)
    elements = ET.SubElement(sys_node, _q("ssd:Elements"))
    for comp in system.components:
        md = descriptions[comp.name]
        types = {v.name: value_type(v) for v in flat_variables(md)}
        node = ET.SubElement(elements, _q("ssd:Component"), name=comp.name, type=FMU_TYPE,
                             source=f"resources/{Path(comp.fmu).name}")
        connectors = ET.SubElement(node, _q("ssd:Connectors"))
        for v in flat_variables(md):
            if v.causality in ("input", "output") and types[v.name] in TYPES:
                _typed(ET.SubElement(connectors, _q("ssd:Connector"), name=v.name,
                                     kind=v.causality), "ssc", types[v.name])
        mine = {split_name(q)[1]: value for q, value in values.items()
                if instance_of(q) == comp.name}
        if mine:
            ssv = f"resources/{set_name}/{comp.name}.ssv"
            files[ssv] = _ssv(set_name, mine, types)
            bindings = ET.SubElement(node, _q("ssd:ParameterBindings"))
            ET.SubElement(bindings, _q("ssd:ParameterBinding"), source=ssv)
        if comp.rate != 1:  # after the bindings: ssd:TComponent's sequence
            annotation = ET.SubElement(ET.SubElement(node, _q("ssd:Annotations")),
                                       _q("ssc:Annotation"), type=RATE_ANNOTATION)
            ET.SubElement(annotation, _q("mc:Rate"), every=str(int(comp.rate)))
    connections = ET.SubElement(sys_node, _q("ssd:Connections"))
    for c in system.connections:
        (a, y), (b, u) = split_name(c.source), split_name(c.target)
        ET.SubElement(connections, _q("ssd:Connection"), startElement=a, startConnector=y,
                      endElement=b, endConnector=u)
    experiment = {"startTime": repr(float(system.start_time))}
    if system.stop_time is not None:
        experiment["stopTime"] = repr(float(system.stop_time))
    node = ET.SubElement(root, _q("ssd:DefaultExperiment"), **experiment)
    if step is not None:
        annotation = ET.SubElement(ET.SubElement(node, _q("ssd:Annotations")),
                                   _q("ssc:Annotation"), type=OSP_ANNOTATION)
        algorithm = ET.SubElement(annotation, _q("osp:Algorithm"))
        ET.SubElement(algorithm, _q("osp:FixedStepAlgorithm"), baseStepSize=repr(float(step)))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
