"""The command lines' argument parser: a usage error is one line and a hint.

`Parser` is an argparse.ArgumentParser whose error, instead of the usage
dump, prints two lines on stderr and exits with code 2:

    mgsta-cosim run: error: argument --step: 'abc' is not a positive number
    hint: mgsta-cosim run --help

An unrecognized argument is reported by the (sub)command that did not know
it, so the hint names that command's help."""
from __future__ import annotations

import argparse

__all__ = ["Parser"]

_OWNER = "_usage_error_owner"
"""Namespace attribute naming the parser that left arguments unrecognized."""


class Parser(argparse.ArgumentParser):
    """argparse.ArgumentParser with one-line usage errors plus a hint (see
    the module); pass it as `parser_class` to add_subparsers."""

    def error(self, message: str):
        """Print `message` as `PROG: error: message` and `hint: PROG --help`
        on stderr and exit with code 2 (never returns)."""
        self.exit(2, f"{self.prog}: error: {message}\nhint: {self.prog} --help\n")

    def parse_known_args(self, args=None, namespace=None):
        """argparse's parse_known_args; notes in the namespace which (sub)parser
        left arguments unrecognized, for parse_args to report them.

        Parameters
        ----------
        args : the arguments
        namespace : the namespace parsed into

        Returns
        -------
        (namespace, unrecognized)
        """
        namespace, extras = super().parse_known_args(args, namespace)
        if extras:
            vars(namespace).setdefault(_OWNER, self)
        return namespace, extras

    def parse_args(self, args=None, namespace=None):
        """Parse the arguments; an unrecognized argument is a usage error of the
        command that did not know it.

        Parameters
        ----------
        args : the arguments, default sys.argv[1:]
        namespace : the namespace parsed into, default a new one

        Returns
        -------
        the namespace
        """
        namespace, extras = self.parse_known_args(args, namespace)
        owner = vars(namespace).pop(_OWNER, self)
        if extras:
            owner.error(f"unrecognized arguments: {' '.join(extras)}")
        return namespace
