"""Reading a user's text file (a run file, a gains file) with one line for
what goes wrong."""
from __future__ import annotations

from pathlib import Path

__all__ = ["read_text"]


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
