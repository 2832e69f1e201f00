"""Reading a user's text file (a run file, a gains file, a campaign spec)
with one line for what goes wrong."""
from __future__ import annotations

import os
import stat
import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser as a package
    import tomli as tomllib

__all__ = ["MAX_TEXT", "read_text", "read_toml"]

MAX_TEXT = 16 * 2**20
"""The largest user text file read (bytes): a run file, gains file or
campaign spec is a few kB."""

def read_text(path: Path, what: str, kind: str, error: type[Exception]) -> str:
    """The UTF-8 text of a file.

    Parameters
    ----------
    path : the file
    what : what it is for, in the message ("the run file")
    kind : the format, in "not a `kind` file" (e.g. "TOML")
    error : the exception class raised

    Raises
    ------
    error
        with one line naming the file when it cannot be read, is no regular file
        (a FIFO, /dev/zero: never read), holds more than MAX_TEXT bytes or is
        not UTF-8 ("not a `kind` file")
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # a FIFO opens without a writer
        with os.fdopen(fd, "rb") as file:
            mode = os.fstat(fd).st_mode
            if not stat.S_ISREG(mode):
                kind_of = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
                raise error(f"{path}: cannot read {what} ({kind_of})")
            data = file.read(MAX_TEXT + 1)
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    if len(data) > MAX_TEXT:
        raise error(f"{path}: cannot read {what} (larger than {MAX_TEXT} bytes)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise error(f"{path}: not a {kind} file (not UTF-8 text)") from None
    return text.replace("\r\n", "\n").replace("\r", "\n")  # as text mode reads it


def read_toml(path: Path, what: str, error: type[Exception]) -> dict:
    """The table of a TOML file.

    Parameters
    ----------
    path : the file
    what : what it is, see read_text
    error : the exception class raised

    Raises
    ------
    error
        with one line, giving the line of a TOML syntax error, and for arrays or
        tables nested too deeply and integers of over 4300 digits
    """
    text = read_text(path, what, "TOML", error)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not a TOML file ({exc})") from None
    except RecursionError:
        raise error(f"{path}: {what} has arrays or tables nested too deeply") from None
    except ValueError as exc:  # an integer of over 4300 digits
        raise error(f"{path}: {what} has a value that cannot be read ({exc})") from None
