"""The order of gets and sets at a communication point.

Gauss-Seidel: every output is read after the connected inputs it depends on
directly (ModelStructure/Outputs `dependencies`; absent = all inputs) were
set, so direct feedthrough is exact within the step. A loop of direct
feedthrough cannot be ordered and is reported with the variables on it.

Jacobi (ecos's fixed-step algorithm): every FMU's outputs are read once
right after its doStep, and the connected inputs for the next step are set
from those values; see `master` for the whole sequence.
"""
from __future__ import annotations

from dataclasses import dataclass

from .errors import CoSimulationError
from .instance import TYPES, value_type
from .names import split_name

__all__ = ["Batch", "group", "outputs", "gauss_seidel", "jacobi"]


@dataclass
class Batch:
    """One fmi2Get*/fmi2Set* call: `kind` "get" or "set", of `variables`
    (names) of one `type` of one `instance`."""

    kind: str  # "get" or "set"
    instance: str
    type: str
    variables: list[str]


def group(keys: list, instances: dict) -> list[Batch]:
    """Batches for `keys`: gets before sets, one batch per instance and type.

    Parameters
    ----------
    keys : nodes (kind, instance, variable)
    instances : name -> FmuInstance
    """
    batches = []
    for kind in ("get", "set"):
        for name, inst in instances.items():
            for type_ in TYPES:
                names = [v for k, i, v in keys if k == kind and i == name
                         and value_type(inst.variables[v]) == type_]
                if names:
                    batches.append(Batch(kind, name, type_, names))
    return batches


def _cycle(pending: dict) -> str:
    """A loop among nodes none of which can be ordered, in data-flow order."""
    node = next(iter(pending))
    path: list = []
    while node not in path:
        path.append(node)
        node = next(d for d in pending[node] if d in pending)
    loop = path[path.index(node):]
    loop.reverse()  # dependencies point upstream; show the data flow
    names = [f"{i}.{v}" for _, i, v in loop]
    return " -> ".join(names + names[:1])


def outputs(inst) -> list:
    """The outputs of `inst` (an FmuInstance) of a type the master connects."""
    return [v for v in inst.of("output") if value_type(v) in TYPES]


def gauss_seidel(instances: dict, sources: dict) -> list[Batch]:
    """Gets and sets in dependency order, as batches.

    Parameters
    ----------
    instances : name -> FmuInstance
    sources : each connected input ("instance.input") -> its source output

    Raises
    ------
    CoSimulationError
        for an algebraic loop of direct feedthrough (it names the loop)
    """
    deps: dict = {}
    for inst in instances.values():
        for out in outputs(inst):
            deps[("get", inst.name, out.name)] = {
                ("set", inst.name, i.name) for i in inst.feedthrough(out)
                if f"{inst.name}.{i.name}" in sources}
    for target, source in sources.items():
        deps[("set", *split_name(target))] = {("get", *split_name(source))}
    order: list[Batch] = []
    done: set = set()
    while deps:
        ready = [k for k, d in deps.items() if d <= done]
        if not ready:
            raise CoSimulationError(f"algebraic loop of direct feedthrough, cannot be "
                                    f"ordered: {_cycle(deps)}")
        order += group(ready, instances)
        done.update(ready)
        for k in ready:
            del deps[k]
    return order


def jacobi(instances: dict, sources: dict) -> tuple[list[Batch], list[Batch]]:
    """(gets of every output, sets of every connected input), per instance.

    Parameters
    ----------
    instances : name -> FmuInstance
    sources : input -> output
    """
    gets = [("get", i.name, v.name) for i in instances.values() for v in outputs(i)]
    sets = [("set", *split_name(target)) for target in sources]
    return group(gets, instances), group(sets, instances)
