"""A run's output files, never lost or mixed (the command line's `run` and
`simulate`; the engine knows nothing of it).

A run writes one CSV and, beside it in the same folder, files made from the
same run (figures, a summary). `OutputFiles` guards them:

- before anything runs, it checks the place: the folder is made if missing,
  an existing path on the way must be a folder, each output path must be a
  regular file if it exists, and the folder must take a small file (a
  folder that is a file, not writable, on a read-only or full file system
  gives one line, `OutputError`);
- it takes a lock, `<csv>.lock` beside the CSV, created exclusively and
  holding the PID of the run: a second run into the same files refuses
  with one line naming the lock; a lock whose process no longer runs (its
  PID is dead) is taken over with a warning;
- the run writes every file under its own name in the staging folder
  `<csv>.part/` beside the CSV, and `commit` moves them into place together
  at the end (an output of the set without a new version is removed, so the
  folder never mixes two runs); a run may commit in steps (its CSV and
  record first, once complete, its figures later): a file moved in by an
  earlier step stays; without a commit (a run that failed before its first
  step) the folder is left as it was;
- the staging folder and the lock are removed at the end, also on failure
  and Ctrl-C.
"""
from __future__ import annotations

import os
import re
import shutil
import stat
import warnings
from pathlib import Path
from typing import Iterable, Sequence

__all__ = ["OutputError", "OutputFiles", "LOCK_SUFFIX", "PART_SUFFIX", "lock_path",
           "staging_folder", "MAX_NAME", "check_base_name"]

LOCK_SUFFIX = ".lock"
"""The lock file of output `x.csv` is `x.csv.lock`."""
PART_SUFFIX = ".part"
"""The files of a run into `x.csv` are written in the folder `x.csv.part/` first."""
_READ_LIMIT = 64
"""Bytes read from a lock file at most (a PID and a newline)."""
MAX_NAME = 100
"""The longest base name of a run's files (characters; the longest file
name made from it, <name>_configuration.png, stays far below 255 bytes)."""
_SAFE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+=-]*")
"""A base name safe in a file name everywhere: ASCII letters, digits and
. _ + = -, starting with a letter or a digit."""


class OutputError(Exception):
    """The output cannot be written or is in use: one line saying where and why."""


def check_base_name(name: str) -> str:
    """`name` if it is a safe base name for a run's files (<name>.csv, ...):
    1 to MAX_NAME ASCII letters, digits and . _ + = -, starting with a
    letter or digit (so no path separator, no "..", no hidden file).

    Raises
    ------
    OutputError
        (one line saying why) otherwise
    """
    if not name:
        raise OutputError("the name of the output files is empty")
    if "/" in name or "\\" in name or os.sep in name:
        raise OutputError(f"the name '{name}' holds a path separator: give a file name "
                          f"without a folder (--out chooses the folder)")
    if name in (".", ".."):
        raise OutputError(f"the name '{name}' is not a file name")
    if len(name) > MAX_NAME:
        raise OutputError(f"the name '{name[:20]}...' is longer than {MAX_NAME} characters")
    if not _SAFE_NAME.fullmatch(name):
        raise OutputError(f"the name {name!r} is not safe in a file name: use ASCII letters, "
                          f"digits and . _ + = -, starting with a letter or digit")
    return name


def lock_path(csv: Path | str) -> Path:
    """The lock file guarding the run's output `csv` (a path)."""
    csv = Path(csv)
    return csv.with_name(csv.name + LOCK_SUFFIX)


def staging_folder(csv: Path | str) -> Path:
    """The folder where a run into `csv` (a path) writes its files before
    they are moved into place."""
    csv = Path(csv)
    return csv.with_name(csv.name + PART_SUFFIX)


class OutputFiles:
    """The files of one run: a CSV and `companions` beside it, written in a
    staging folder and moved into place by `commit`. Use as a context
    manager: entering checks the place and takes the lock (OutputError if
    it cannot), leaving removes the staging folder and the lock."""

    def __init__(self, csv: Path | str, companions: Sequence[str] = (), csv_kept: bool = True):
        """The files of a run into `csv`.

        Parameters
        ----------
        csv : the result file
        companions : names of the other files of the run, written in the same
            folder (e.g. figures)
        csv_kept : whether the CSV is one of the set; False: it is written in the
            staging folder only (the stream other formats are made from), never
            moved into place, and a CSV there is left as it is; default True
        """
        self.csv = Path(csv)
        self.folder = self.csv.parent
        self.names = [self.csv.name, *companions] if csv_kept else list(companions)
        self.lock = lock_path(self.csv)
        self.staging = staging_folder(self.csv)
        self.token = f"{os.getpid()}\n"
        self.created: list[Path] = []   # folders made for the output, innermost first
        self.locked = self.committed = False
        self.moved: set[str] = set()   # names of the set moved into place so far
        self.kept = False   # a commit failed: the staging folder stays for the user

    @property
    def staged_csv(self) -> Path:
        """Where the run writes its CSV (in the staging folder)."""
        return self.staging / self.csv.name

    def staged(self, name: str) -> Path:
        """Where the run writes the file `name` of its set."""
        return self.staging / name

    def final(self, path: Path | str) -> Path:
        """The place of `path` once moved: a staged path's final path, any
        other path as it is."""
        path = Path(path)
        return self.folder / path.name if path.parent == self.staging else path

    def public(self, text: str) -> str:
        """`text` (e.g. an error message) with the staged paths of the set
        named by their final paths: the staging folder is no business of
        the user's."""
        for name in dict.fromkeys([self.csv.name, *self.names]):
            text = text.replace(str(self.staged(name)), str(self.folder / name))
        return text

    def __enter__(self) -> "OutputFiles":
        try:
            self._check_names()
            _make_folder(self.folder, self.created)
            self._take_lock()
            _clear_leftover(self.staging)
            self.staging.mkdir()
        except OutputError:
            self.__exit__(None, None, None)
            raise
        except OSError as exc:
            self.__exit__(None, None, None)
            raise OutputError(f"cannot write in {self.folder}: {_reason(exc)}") from None
        return self

    def __exit__(self, *exc) -> bool:
        if self.locked:  # the staging folder is ours only while we hold the lock
            if not self.kept:
                shutil.rmtree(self.staging, ignore_errors=True)
            if _read_lock(self.lock) == self.token:
                self.lock.unlink()
        self.locked = False
        if not self.committed:
            for folder in self.created:
                _remove_empty(folder)
        return False

    def commit(self, complete: Iterable[str] | None = None) -> list[Path]:
        """Move the staged files named in `complete` (default: every file
        of the set but one moved in earlier and not staged again) into
        place, one rename each, and remove the old files of the set that
        have no new version (a file moved in by an earlier commit stays).

        Returns
        -------
        the paths moved in
        """
        if complete is None:
            complete = [name for name in self.names
                        if name not in self.moved or self.staged(name).exists()]
        complete = set(complete)
        moved = []
        try:
            for name in self.names:
                final = self.folder / name
                if name in complete:
                    os.replace(self.staging / name, final)
                    moved.append(final)
                    self.moved.add(name)
                elif name not in self.moved and (final.is_file() or final.is_symlink()):
                    final.unlink()
        except OSError as exc:
            self.kept = True
            raise OutputError(f"cannot move the results into {self.folder}: {_reason(exc)}; "
                              f"they are kept in {self.staging}") from None
        self.committed = True
        return moved

    def _check_names(self) -> None:
        """Refuse output names that are the lock's or the staging folder's,
        and output paths that exist but are not regular files."""
        if self.csv.name.endswith((LOCK_SUFFIX, PART_SUFFIX)):
            raise OutputError(f"cannot write {self.csv}: names ending in {LOCK_SUFFIX} or "
                              f"{PART_SUFFIX} are kept for the lock and unfinished files")
        for name in self.names:
            path = self.folder / name
            if path.is_dir():
                raise OutputError(f"cannot write {path}: it is a folder, not a file")
            if path.exists() and not path.is_file():
                raise OutputError(f"cannot write {path}: it is not a regular file "
                                  f"(the results are written beside it and moved into place)")

    def _take_lock(self) -> None:
        """Create the lock exclusively with this process's PID; take over a
        lock whose process no longer runs (once)."""
        for attempt in range(2):
            try:
                fd = os.open(self.lock, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                text = _read_lock(self.lock)
                pid = _pid(text)
                if pid is None or _alive(pid) or attempt:
                    raise OutputError(_held_message(self.lock, pid)) from None
                _take_over(self.lock, text, pid)
                continue
            try:
                os.write(fd, self.token.encode())
                os.fsync(fd)
            except OSError:
                os.close(fd)
                self.lock.unlink()
                raise
            os.close(fd)
            self.locked = True
            return


def _make_folder(folder: Path, made: list[Path]) -> None:
    """Make `folder` and its missing parents.

    Parameters
    ----------
    folder : the folder
    made : each folder made is added to it (innermost first)

    Raises
    ------
    OutputError
        if a path on the way is a file
    """
    missing = []
    existing = folder
    while not existing.exists() and existing != existing.parent:
        missing.append(existing)
        existing = existing.parent
    if not existing.is_dir():
        what = "it" if existing == folder else str(existing)
        raise OutputError(f"cannot write in {folder}: {what} is a file, not a folder")
    for path in reversed(missing):
        path.mkdir()
        made.insert(0, path)


def _clear_leftover(staging: Path) -> None:
    """Remove the staging folder an earlier run left (it was killed), with
    a warning: the lock is ours, so nothing else writes there."""
    if not (staging.exists() or staging.is_symlink()):
        return
    warnings.warn(f"removing {staging}, the unfinished output of an earlier run", stacklevel=2)
    if staging.is_dir() and not staging.is_symlink():
        shutil.rmtree(staging)
    else:
        staging.unlink()


def _take_over(lock: Path, text: str, pid: int) -> None:
    """Remove the stale `lock` with a warning.

    A guard file, created exclusively, makes sure two runs taking it over at
    once remove it only once.

    Parameters
    ----------
    lock : the lock file
    text : its content
    pid : the dead process that held it
    """
    guard = lock.with_name(lock.name + ".takeover")
    try:
        fd = os.open(guard, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
    except FileExistsError:
        raise OutputError(f"{lock} is being taken over by another run (if none is, "
                          f"remove {guard})") from None
    try:
        if _read_lock(lock) == text:
            warnings.warn(f"taking over the lock {lock} of process {pid}, which no longer runs",
                          stacklevel=2)
            lock.unlink()
    finally:
        os.close(fd)
        guard.unlink()


def _read_lock(lock: Path) -> str | None:
    """The text of `lock` if it is a regular file (not followed if a
    symbolic link, at most _READ_LIMIT bytes), else None."""
    try:
        fd = os.open(lock, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        return os.read(fd, _READ_LIMIT).decode("ascii", "replace")
    finally:
        os.close(fd)


def _pid(text: str | None) -> int | None:
    """The PID a lock's `text` holds, None if it holds none."""
    text = (text or "").strip()
    return int(text) if text.isascii() and text.isdigit() and 0 < int(text) < 2**31 else None


def _alive(pid: int) -> bool:
    """Whether process `pid` runs (on this machine)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True   # it runs, as another user
    return True


def _held_message(lock: Path, pid: int | None) -> str:
    """The one line refusing a run because of `lock`.

    Parameters
    ----------
    lock : the lock file
    pid : the process holding it, None if unknown
    """
    if pid is None:
        return (f"another run is writing this output: {lock} exists (remove it if no run "
                f"is writing there)")
    return f"another run (process {pid}) is writing this output: {lock} exists"


def _reason(exc: OSError) -> str:
    """An OSError's reason as words, e.g. 'No space left on device'."""
    return exc.strerror or str(exc)


def _remove_empty(folder: Path) -> None:
    """Remove `folder` if it is empty."""
    try:
        folder.rmdir()
    except OSError:
        pass
