"""The system data model: components, connections, a system.

Plain data, no behaviour of the engine: the SSP reader and writer
(`ssp`), the checks (`validate`) and the run loop (`master`) all work on
these three classes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["Component", "Connection", "System"]


@dataclass
class Component:
    """An FMU instance in a system.

    Parameters
    ----------
    name : how connections, records and start values refer to it
    fmu : path of the FMU file (None: missing, reported by the checks)
    start_values : variable name -> value set before initialization
    rate : it steps every `rate`-th communication point (over rate h), its
        outputs held in between (1: at every point)
    """

    name: str
    fmu: Path | str | None
    start_values: dict = field(default_factory=dict)
    rate: int = 1


@dataclass(frozen=True)
class Connection:
    """`source` ("instance.output") feeds `target` ("instance.input")."""

    source: str
    target: str


@dataclass
class System:
    """FMU components, their connections and named parameter sets.

    Parameters
    ----------
    name : the system's name
    components : the Component list
    connections : the Connection list
    parameter_sets : set name -> {"instance.variable": value}, in document order;
        of an SSP, one per .ssd variant (see `ssp`)
    start_time, stop_time : the DefaultExperiment, s (stop_time None if the file has none)
    problems : lines found while reading the system file, reported with the
        engine's checks before anything runs
    unpacked : keeps the folder an SSP archive was unpacked into alive
        (read_ssp), None otherwise
    """

    name: str
    components: list
    connections: list
    parameter_sets: dict = field(default_factory=dict)
    start_time: float = 0.0
    stop_time: float | None = None
    problems: list = field(default_factory=list)
    unpacked: object = field(default=None, repr=False, compare=False)
