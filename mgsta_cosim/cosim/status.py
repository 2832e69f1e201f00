"""FMI status codes (fmi2Status; fmi3Status has the same values, without
fmi2Pending) as the master reads them, and the failure of a call."""
from __future__ import annotations

from enum import IntEnum

__all__ = ["Status", "failed", "status_name", "FmuFailure"]


class Status(IntEnum):
    """fmi2Status: what every fmi2 function returns."""

    OK = 0
    WARNING = 1
    DISCARD = 2
    ERROR = 3
    FATAL = 4
    PENDING = 5


def failed(status: int) -> bool:
    """True for a status worse than fmi2Warning (the call did not succeed).

    Parameters
    ----------
    status : the integer an fmi2 function returned

    Returns
    -------
    whether the master must stop or report it
    """
    return status > Status.WARNING


def status_name(status: int, prefix: str = "fmi2") -> str:
    """The FMI name of a status ("fmi2Error"), or "status N" if unknown.

    Parameters
    ----------
    status : the integer an FMI function returned
    prefix : "fmi2" or "fmi3" (which has no Pending)

    Returns
    -------
    the name as the FMI standard spells it
    """
    try:
        name = _NAMES[Status(status)]
    except ValueError:
        return f"status {status}"
    if prefix == "fmi3" and status == Status.PENDING:
        return f"status {status}"
    return prefix + name


_NAMES = {Status.OK: "OK", Status.WARNING: "Warning", Status.DISCARD: "Discard",
          Status.ERROR: "Error", Status.FATAL: "Fatal", Status.PENDING: "Pending"}


class FmuFailure(Exception):
    """An FMI call of an instance returned a status worse than Warning (or,
    with `detail`, did what the master does not allow).

    Parameters
    ----------
    instance : the FmuInstance (its `prefix` names the status)
    function : the FMI call
    status : what it returned
    detail : what went wrong instead of "returned <status>", or None
    """

    def __init__(self, instance, function: str, status: int, detail: str | None = None):
        self.outcome = detail or f"returned {status_name(status, instance.prefix)}"
        super().__init__(f"{function} {self.outcome}")
        self.instance, self.function, self.status = instance, function, status
