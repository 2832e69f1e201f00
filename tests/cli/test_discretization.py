"""`python -m mgsta_cosim.cli.discretization`, the command of
docs/discretization.md (its runs: tests/study/test_discretization.py): its
options and a usage error in one line plus a hint."""
import pytest

from mgsta_cosim.cli.discretization import PROG, main


def test_help_names_the_options(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: {PROG} ") and "--models" in out and "--out" in out


def test_bad_option_is_one_line_and_a_hint(capsys):
    with pytest.raises(SystemExit) as e:
        main(["--steps", "3"])
    assert e.value.code == 2
    assert capsys.readouterr().err.splitlines() == [
        f"{PROG}: error: unrecognized arguments: --steps 3", f"hint: {PROG} --help"]
