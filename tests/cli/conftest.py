"""The CLI tests run `mgsta-cosim` in the test process (the `cli`
fixture); only the tests of the process itself (signals, pipes, a lock
held by another process, a file size limit, the installed command) start one."""
from __future__ import annotations

from dataclasses import dataclass

import pytest

from mgsta_cosim.cli import main


@dataclass
class Done:
    """What a command did: its exit code and what it printed."""

    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def cli(capsys, monkeypatch, tmp_path):
    """`cli(*args)`: `mgsta-cosim *args` run by main() in this process with
    tmp_path as the current folder; a Done of what this call printed. A
    usage error or --help (argparse's SystemExit) gives its exit code."""
    monkeypatch.chdir(tmp_path)

    def run(*args) -> Done:
        capsys.readouterr()   # what was printed before this call
        try:
            code = main([str(arg) for arg in args])
        except SystemExit as exc:
            code = exc.code
        return Done(code, *capsys.readouterr())
    return run
