"""FMI 2.0 status codes (fmi2Status) as the master reads them."""
from __future__ import annotations

from enum import IntEnum

__all__ = ["Status", "failed", "status_name"]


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


def status_name(status: int) -> str:
    """The FMI name of a status ("fmi2Error"), or "status N" if unknown.

    Parameters
    ----------
    status : the integer an fmi2 function returned

    Returns
    -------
    the name as the FMI standard spells it
    """
    try:
        return _NAMES[Status(status)]
    except ValueError:
        return f"status {status}"


_NAMES = {Status.OK: "fmi2OK", Status.WARNING: "fmi2Warning", Status.DISCARD: "fmi2Discard",
          Status.ERROR: "fmi2Error", Status.FATAL: "fmi2Fatal", Status.PENDING: "fmi2Pending"}
