"""The naming rule of a system's variables: "instance.variable", the
instance up to the first dot, the variable after it (e.g. "robot.q[1]",
"a.b.c" is variable "b.c" of instance "a")."""
from __future__ import annotations

from .errors import CoSimulationError

__all__ = ["NameProblem", "split_name", "instance_of"]


class NameProblem(CoSimulationError, ValueError):
    """A name that is not "instance.variable" (one line saying so)."""


def split_name(qualified: str) -> tuple[str, str]:
    """`qualified`, e.g. "robot.q[1]", as ("robot", "q[1]"). Raises
    NameProblem when the instance or the variable is missing."""
    instance, dot, variable = qualified.partition(".")
    if not dot or not instance or not variable.strip():
        raise NameProblem(f"'{qualified}' is not of the form instance.variable")
    return instance, variable


def instance_of(qualified: str) -> str:
    """The instance part of `qualified` ("" when it has no dot)."""
    return qualified.partition(".")[0] if "." in qualified else ""
