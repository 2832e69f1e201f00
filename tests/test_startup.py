"""The command line starts light: building the parser, `--version`,
`--help` and every `COMMAND --help` import none of the heavy libraries,
and `run` and `simulate` import only what they use. Each check runs in a
fresh interpreter (the test session itself has imported everything)."""
import argparse
import json
import subprocess
import sys

import pytest

from mgsta_cosim.cli import parser
from mgsta_cosim.cosim.algorithms import ALGORITHMS
from mgsta_cosim.cosim.options import ALGORITHM_NAMES
from mgsta_cosim.study.closed_loop import SCENARIOS
from mgsta_cosim.study.options import SCENARIO_NAMES

HEAVY = ("dask", "distributed", "matplotlib", "scipy.stats", "fmpy", "nbformat", "numpy", "tqdm")
"""Libraries the start of the command line must not import."""
DISTRIBUTED = ("dask", "distributed", "nbformat", "scipy.stats")
"""Libraries only `campaign` needs (and the notebooks)."""

_IMPORTED = """
import json, sys
from mgsta_cosim.cli import main, parser
argv = json.loads(sys.argv[1])
try:
    main(argv) if argv is not None else parser()
except SystemExit:
    pass
print(json.dumps(sorted(sys.modules)))
"""


def imported(argv, cwd=None) -> set:
    """The modules imported by a fresh interpreter that runs `mgsta-cosim
    ARGV` (argv None: only builds the parser) in folder `cwd`."""
    done = subprocess.run([sys.executable, "-c", _IMPORTED, json.dumps(argv)], cwd=cwd,
                          capture_output=True, text=True, check=True)
    return set(json.loads(done.stdout.splitlines()[-1]))


def loaded(modules: set, names) -> list:
    """The `names` (packages or modules) of which `modules` holds any part."""
    return [name for name in names if any(m == name or m.startswith(name + ".") for m in modules)]


def help_argvs(p=None) -> list:
    """`--version`, and `--help` of the parser `p` (default: `mgsta-cosim`'s)
    and of every subparser under it, recursively, as command lines."""
    p = p or parser()
    argvs = [p.prog.split()[1:] + ["--help"]]
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                argvs += help_argvs(sub)
    return argvs if p.prog.count(" ") else [["--version"], *argvs]


def test_building_the_parser_imports_nothing_heavy():
    assert loaded(imported(None), HEAVY) == []


@pytest.mark.parametrize("argv", help_argvs(), ids=" ".join)
def test_version_and_help_import_nothing_heavy(argv):
    assert loaded(imported(argv), HEAVY) == []


def test_simulate_imports_neither_dask_nor_matplotlib(models, tmp_path):
    modules = imported(["simulate", str(models / "ClosedLoop.ssp"), "--stop-time", "0.01",
                        "--out", str(tmp_path / "run.csv")], cwd=tmp_path)
    assert "mgsta_cosim.cosim.master" in modules  # it did run
    assert loaded(modules, DISTRIBUTED + ("matplotlib",)) == []


@pytest.mark.slow
def test_run_imports_no_dask(models, tmp_path):
    modules = imported(["run", "--models", str(models), "--stop-time", "0.01",
                        "--out", str(tmp_path)], cwd=tmp_path)
    assert "matplotlib" in modules  # it drew the figures
    assert loaded(modules, DISTRIBUTED) == []


def test_the_light_choices_are_the_engines_and_the_studys():
    assert tuple(ALGORITHMS) == ALGORITHM_NAMES
    assert tuple(SCENARIOS) == SCENARIO_NAMES

