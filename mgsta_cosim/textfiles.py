"""Reading a user's text file (a run file, a gains file, a campaign spec)
with one line for what goes wrong."""
from __future__ import annotations

import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10: the same parser as a package
    import tomli as tomllib

__all__ = ["read_text", "read_toml"]


def read_text(path: Path, what: str, kind: str, error: type[Exception]) -> str:
    """The UTF-8 text of file `path`, `what` it is for the message ("the run
    file"); raises `error` with one line naming the file when it cannot be
    read or is not UTF-8 ("not a `kind` file", e.g. kind "TOML")."""
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise error(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise error(f"{path}: not a {kind} file (not UTF-8 text)") from None


def read_toml(path: Path, what: str, error: type[Exception]) -> dict:
    """The table of TOML file `path` (`what` it is, see read_text); raises
    `error` with one line, giving the line of a TOML syntax error."""
    try:
        return tomllib.loads(read_text(path, what, "TOML", error))
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{path}: not a TOML file ({exc})") from None
