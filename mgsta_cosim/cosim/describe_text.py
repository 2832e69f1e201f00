"""The dicts of `describe` as text for a terminal (`mgsta-cosim info`).

An FMU: its identity, its interfaces' capabilities, platforms, the
DefaultExperiment, its units with their base-unit exponents, then one row
per variable: name, causality, variability, type (of an FMI 3.0 array
with its shape, Float64[3] or Float64[2,3]), unit, start (of an array its
elements' joined by ","), description ("-" for an empty cell, so each row
splits on whitespace into seven fields, the description last). An SSP: its components, connections,
parameter sets with their values, the DefaultExperiment, problems and
notes, then each component's FMU if it was described in full. The
components' table has a rate column when a component's rate is not 1.
"""
from __future__ import annotations

from .describe import IDENTITY
from .errors import shown

__all__ = ["format_fmu", "format_ssp", "format_description", "COLUMNS"]

COLUMNS = ("name", "causality", "variability", "type", "unit", "start", "description")
"""The columns of the variable table."""


def _cell(value) -> str:
    """A table cell: "-" for None or "", true/false for a bool."""
    if value is None or value == "":
        return "-"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return ",".join(map(str, value))
    return str(value)


def _type(variable: dict) -> str:
    """The type cell of a variable: its type, with its shape if it is an array."""
    shape = variable.get("shape")
    return f"{variable['type']}[{','.join(map(str, shape))}]" if shape else variable["type"]


def _table(rows: list[tuple], indent: str = "  ") -> list[str]:
    """`rows` as lines of left-aligned columns; the last column is not padded.

    Parameters
    ----------
    rows : tuples of cells; the first is the header
    indent : the lines' indent, default two spaces
    """
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]) - 1)]
    return [indent + "  ".join([cell.ljust(w) for cell, w in zip(row, widths)] + [row[-1]])
            .rstrip() for row in rows]


def _seconds(value) -> str:
    return "-" if value is None else f"{value:g} s"


def _experiment(experiment: dict | None) -> str:
    """The DefaultExperiment as one line."""
    if experiment is None:
        return "default experiment: none"
    names = {"startTime": "start", "stopTime": "stop", "stepSize": "step"}
    parts = [f"{label} {_seconds(experiment.get(key))}" for key, label in names.items()
             if key in experiment]
    if experiment.get("tolerance") is not None:
        parts.append(f"tolerance {experiment['tolerance']:g}")
    return "default experiment: " + ", ".join(parts)


def _powers(powers: dict) -> str:
    """Base-unit exponents as "kg m2 s-3 A-1" (1 if there are none)."""
    parts = [base if power == 1 else f"{base}{power}" for base, power in powers.items()
             if base not in ("factor", "offset")]
    text = " ".join(parts) or "1"
    if "factor" in powers:
        text = f"{powers['factor']:g} {text}"
    if "offset" in powers:
        text += f" + {powers['offset']:g}"
    return text


def _interface(title: str, interface: dict | None) -> list[str]:
    """Lines of one interface (co-simulation, model exchange) and its flags.

    Parameters
    ----------
    title : the interface's name, as shown
    interface : describe_fmu's dict of it, or None (no such interface)
    """
    if interface is None:
        return [f"{title}: no"]
    flags = [(key, _cell(value)) for key, value in interface.items() if key != "modelIdentifier"]
    return ([f"{title}: yes (modelIdentifier {interface['modelIdentifier']})"]
            + _table([("capability", "value"), *flags], "  ")[1:])


def format_fmu(info: dict) -> str:
    """describe_fmu's dict `info` as text (see the module's docstring)."""
    lines = [f"FMU: {info['file']}"]
    for key in IDENTITY:
        if info.get(key):
            fmi3_token = key == "guid" and info["fmiVersion"] != "2.0"
            lines.append(f"{'instantiationToken' if fmi3_token else key}: {info[key]}")
    lines += _interface("co-simulation", info["coSimulation"])
    lines += _interface("model exchange", info["modelExchange"])
    platforms = ", ".join(info["platforms"]) or "none"
    lines.append(f"binaries for: {platforms}; sources: {'yes' if info['sources'] else 'no'}")
    lines.append(_experiment(info["defaultExperiment"]))
    if info["units"]:
        lines.append(f"units ({len(info['units'])}):")
        lines += _table([("unit", "base units"),
                         *[(name, _powers(p)) for name, p in info["units"].items()]])[1:]
    else:
        lines.append("units: none")
    lines.append(f"variables ({len(info['variables'])}):")
    rows = [tuple(_type(v) if c == "type" else _cell(v[c]) for c in COLUMNS)
            for v in info["variables"]]
    lines += _table([COLUMNS, *rows])
    return "\n".join(lines)


def _value(value) -> str:
    """A parameter value as written: repr for a Real, true/false, a quoted String."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def format_ssp(info: dict) -> str:
    """describe_ssp's dict `info` as text (see the module's docstring)."""
    lines = [f"SSP: {info['file']}", f"system: {info['name']}",
             _experiment(info["defaultExperiment"]),
             f"components ({len(info['components'])}):"]
    rated = any(c.get("rate", 1) != 1 for c in info["components"])
    lines += _table([("name",) + ("rate",) * rated + ("source", "model", "GUID"),
                     *[(c["name"],) + (str(c.get("rate", 1)),) * rated
                       + (_cell(c["source"]), _cell(c["modelName"]), _cell(c["guid"]))
                       for c in info["components"]]])
    lines.append(f"connections ({len(info['connections'])}):")
    lines += [f"  {c['from']} -> {c['to']}" for c in info["connections"]]
    lines.append(f"parameter sets ({len(info['parameterSets'])}):")
    for name, values in info["parameterSets"].items():
        lines.append(f"  {name} ({len(values)} values):")
        lines += _table([("variable", "value"),
                         *[(var, _value(value)) for var, value in values.items()]], "    ")[1:]
    for title in ("problems", "notes"):
        if info[title]:
            lines.append(f"{title} ({len(info[title])}):")
            lines += [f"  {shown(line)}" for line in info[title]]
    for component in info["components"]:
        if "fmu" in component:
            lines += ["", f"component {component['name']}:", format_fmu(component["fmu"])]
    return "\n".join(lines)


def format_description(info: dict) -> str:
    """`describe`'s dict `info` as text: format_ssp or format_fmu by its "kind"."""
    return format_ssp(info) if info["kind"] == "SSP" else format_fmu(info)
