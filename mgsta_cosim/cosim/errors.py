"""What the master reports: errors that stop a run, and an early stop; and
`shown`, a user's text as an error quotes it (on one line)."""
from __future__ import annotations

__all__ = ["CoSimulationError", "Interrupted", "StoppedEarly", "shown"]

_ESCAPES = {code: ascii(chr(code))[1:-1]
            for code in (*range(0x20), *range(0x7f, 0xa0), 0x2028, 0x2029)}
"""Control characters and line or paragraph separators (everything
str.splitlines splits at, and ESC) -> their Python escapes (\\n, \\x1b)."""


def shown(text) -> str:
    """`text` (str() of it) as a message quotes it: control characters and
    line breaks escaped as Python writes them (a newline as \\n, ESC as
    \\x1b), so text from a user's file stays on its line of the message."""
    return str(text).translate(_ESCAPES)


class CoSimulationError(RuntimeError):
    """A co-simulation could not be set up, or stopped on a failure.

    `result` holds the rows completed before the failure (None if nothing
    ran), and `time` the communication point at which it happened.
    """

    def __init__(self, message: str, result=None, time: float | None = None):
        """The error, its partial result and its time.

        Parameters
        ----------
        message : what happened
        result : the rows completed (structured array), or None
        time : the communication point, s, or None
        """
        super().__init__(message)
        self.result = result
        self.time = time


class Interrupted(CoSimulationError):
    """The run was interrupted (Ctrl-C or SIGTERM); `result` holds the rows
    completed, `signum` the signal (signal.SIGINT or signal.SIGTERM)."""

    def __init__(self, message: str, result=None, time: float | None = None, signum: int = 2):
        """The interruption, its partial result, its time and signal.

        Parameters
        ----------
        message, result, time : as CoSimulationError's
        signum : the signal that stopped the run (2 SIGINT, 15 SIGTERM)
        """
        super().__init__(message, result, time)
        self.signum = signum


class StoppedEarly(CoSimulationError):
    """An FMU returned fmi2Discard: the run stopped cleanly (every FMU
    terminated) before the stop time; `result` holds every completed step."""
