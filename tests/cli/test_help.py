"""Help that helps (issue #13, item 6): every option of every command says
what it does and its default, the top-level help shows three example
commands that parse, `--version`, and a usage error is one line plus a hint."""
import argparse
import shlex
import subprocess
import sys
import sysconfig
from importlib import metadata
from pathlib import Path

import pytest

from mgsta_cosim import study
from mgsta_cosim.cli.argparser import Parser
from mgsta_cosim.cli import main, parser

ROOT = Path(__file__).resolve().parents[2]
FLAGS = (argparse._StoreTrueAction, argparse._StoreFalseAction)
NO_HELP_NEEDED = (argparse._HelpAction, argparse._VersionAction, argparse._SubParsersAction)


def every_parser(p=None):
    """The parser `p` (default: `mgsta-cosim`'s) and every subparser under it, recursively."""
    p = p or parser()
    found = [p]
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                found += every_parser(sub)
    return found


def test_the_walk_reaches_every_command():
    progs = {p.prog for p in every_parser()}
    assert {f"mgsta-cosim {name}" for name in command_names()} <= progs
    assert {"mgsta-cosim", "mgsta-cosim build", "mgsta-cosim run", "mgsta-cosim simulate",
            "mgsta-cosim campaign", "mgsta-cosim design", "mgsta-cosim design academic",
            "mgsta-cosim design robot"} <= progs


@pytest.mark.parametrize("p", every_parser(), ids=lambda p: p.prog)
def test_every_option_says_what_it_does_and_its_default(p):
    missing = []
    for action in p._actions:
        if isinstance(action, NO_HELP_NEEDED):
            continue
        name = "/".join(action.option_strings) or action.dest
        if not (action.help or "").strip():
            missing.append(f"{name}: no help")
        elif action.option_strings and not isinstance(action, FLAGS) \
                and "default" not in action.help:
            missing.append(f"{name}: help does not state the default: {action.help!r}")
    assert not missing, f"{p.prog}: " + "; ".join(missing)


@pytest.mark.parametrize("p", every_parser(), ids=lambda p: p.prog)
def test_every_command_uses_the_one_line_parser(p):
    assert isinstance(p, Parser)


def test_every_command_has_a_one_line_description_in_the_top_level_help():
    top = parser()
    text = " ".join(top.format_help().split())  # the help wraps long lines
    (commands,) = [a for a in top._actions if isinstance(a, argparse._SubParsersAction)]
    assert [choice.dest for choice in commands._choices_actions] == command_names()
    for choice in commands._choices_actions:
        assert choice.help and "\n" not in choice.help, choice.dest
        assert f"{choice.dest} {' '.join(choice.help.split())}" in text


def example_commands():
    """The example command lines of the top-level help."""
    return [line.strip() for line in parser().format_help().splitlines()
            if line.startswith("  mgsta-cosim ")]


def test_top_level_help_shows_three_examples_that_parse():
    examples = example_commands()
    assert len(examples) == 3
    assert [shlex.split(line)[1] for line in examples] == ["run", "simulate", "campaign"]
    for line in examples:
        args = parser().parse_args(shlex.split(line)[1:])  # a usage error would exit
        assert callable(args.func)
    simulate = parser().parse_args(shlex.split(examples[1])[1:])
    assert simulate.system == "models/ClosedLoop.ssp"
    assert simulate.parameter_set in study.SCENARIOS  # the SSP's sets are the scenarios
    campaign = parser().parse_args(shlex.split(examples[2])[1:])
    assert (ROOT / campaign.spec).is_file()


def test_version_is_the_package_version(capsys):
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    out, err = capsys.readouterr()
    assert out == f"mgsta-cosim {metadata.version('mgsta-cosim')}\n" and err == ""


def command_names():
    """The names of the top-level commands, in the order of COMMANDS."""
    (commands,) = [a for a in parser()._actions if isinstance(a, argparse._SubParsersAction)]
    return list(commands.choices)


USAGE_ERRORS = {
    "unknown command": (["nope"], "mgsta-cosim",
                        "argument COMMAND: invalid choice: 'nope' (choose from "
                        + ", ".join(f"'{name}'" for name in command_names()) + ")"),
    "missing command": ([], "mgsta-cosim", "the following arguments are required: COMMAND"),
    "unknown option": (["run", "--bogus"], "mgsta-cosim run", "unrecognized arguments: --bogus"),
    "unknown option before the command": (["--bogus", "build"], "mgsta-cosim",
                                          "unrecognized arguments: --bogus"),
    "bad value": (["run", "--step", "abc"], "mgsta-cosim run",
                  "argument --step: must be a positive number of seconds, not 'abc'"),
    "missing positional": (["simulate"], "mgsta-cosim simulate",
                           "the following arguments are required: SYSTEM"),
    "bad choice": (["run", "--scenario", "nope"], "mgsta-cosim run",
                   "argument --scenario: invalid choice: 'nope' (choose from "
                   + ", ".join(f"'{name}'" for name in sorted(study.SCENARIOS)) + ")"),
    "missing design example": (["design"], "mgsta-cosim design",
                               "the following arguments are required: EXAMPLE"),
    "unknown design option": (["design", "robot", "--bogus", "1"], "mgsta-cosim design robot",
                              "unrecognized arguments: --bogus 1"),
}


@pytest.mark.parametrize("case", USAGE_ERRORS)
def test_a_usage_error_is_one_line_and_a_hint(case, capsys):
    argv, prog, message = USAGE_ERRORS[case]
    with pytest.raises(SystemExit) as done:
        main(argv)
    assert done.value.code == 2
    out, err = capsys.readouterr()
    assert out == ""
    assert err.splitlines() == [f"{prog}: error: {message}", f"hint: {prog} --help"]


@pytest.mark.parametrize("case", USAGE_ERRORS)
def test_the_hint_is_a_help_command(case, capsys):
    prog = USAGE_ERRORS[case][1]
    with pytest.raises(SystemExit) as done:
        main([*prog.split()[1:], "--help"])
    assert done.value.code == 0
    assert capsys.readouterr().out.startswith(f"usage: {prog} ")


@pytest.mark.parametrize("command", [[str(Path(sysconfig.get_path("scripts")) / "mgsta-cosim")],
                                     [sys.executable, "-m", "mgsta_cosim.cli"]],
                         ids=["console script", "python -m"])
def test_a_usage_error_from_the_installed_command_line(command):
    """A process of its own: the installed entry points themselves."""
    done = subprocess.run([*command, "run", "--step", "abc"], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.splitlines() == [
        "mgsta-cosim run: error: argument --step: must be a positive number of seconds, not 'abc'",
        "hint: mgsta-cosim run --help"]
