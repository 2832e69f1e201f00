"""Co-simulation algorithms: the order of gets and sets at each point.

An algorithm has three methods: `plan(instances, sources)` returns the
batches of gets and sets (schedule.Batch) the coupling builds its
transfers from; `initialize(coupling)` resolves the connections around
initialization mode and leaves it; `exchange(coupling, k)` updates every
input and output after the FMUs stepped to t_k. The run loop calls only
these, so another algorithm is one more class. An optional fourth,
`program(coupling)`, describes `exchange` as opcodes for the compiled
step loop (`step_loop`); an algorithm without it runs in the Python loop.
"""
from __future__ import annotations

from . import schedule
from .exchange import Get, Set
from .step_loop import DRIVE, GET, SEND, SET, TRANSFER

__all__ = ["GaussSeidel", "Jacobi", "ALGORITHMS", "algorithm_named"]


class GaussSeidel:
    """Gets and sets in dependency order (declared direct feedthrough), so
    feedthrough is exact at every t_k; a loop of it is reported."""

    name = "gauss-seidel"

    def plan(self, instances: dict, sources: dict) -> list:
        """Batches in dependency order.

        Parameters
        ----------
        instances : name -> FmuInstance
        sources : connected input -> its source output
        """
        return schedule.gauss_seidel(instances, sources)

    def initialize(self, coupling) -> None:
        """Resolve in initialization mode, leave it, resolve again (coupling: a Coupling)."""
        coupling.resolve()
        coupling.each("exit_initialization")
        coupling.resolve()

    def exchange(self, coupling, k: int) -> None:
        """After the step to t_k: drive the table inputs, then every get and set in order.

        Parameters
        ----------
        coupling : a Coupling
        k : step index
        """
        coupling.drive(k)
        coupling.resolve()

    def program(self, coupling) -> list:
        """`exchange` as (opcode, transfer index) pairs (coupling: a Coupling)."""
        return [(DRIVE, None)] + [(GET if isinstance(op, Get) else SET, i)
                                  for i, op in enumerate(coupling.all_ops)]


class Jacobi:
    """ecos's fixed-step algorithm, call for call: every output read after
    all FMUs stepped, every connected input set from those values."""

    name = "jacobi"

    def plan(self, instances: dict, sources: dict) -> list:
        """Gets of every output, then sets of every connected input.

        Parameters
        ----------
        instances : name -> FmuInstance
        sources : input -> source output
        """
        gets, sets = schedule.jacobi(instances, sources)
        return gets + sets

    def initialize(self, coupling) -> None:
        """ecos: n sweeps in initialization mode for n instances, then one
        after leaving it (coupling: a Coupling)."""
        for i in range(len(coupling.instances)):
            if i:
                for op in coupling.sets:
                    op.send()
            for op in coupling.gets:
                op()
            for op in coupling.sets:
                op.transfer()
        coupling.each("exit_initialization")
        coupling.sweep()
        for op in coupling.gets:
            op()

    def exchange(self, coupling, k: int) -> None:
        """After the step to t_k: read every output, set every input from them, drive
        the table inputs, read every output again (the values recorded at t_k).

        A component of a rate other than 1 is not read again: its outputs stay
        those read after its step, which are held until its next point (what the
        others are given in between, and what its row shows).

        Parameters
        ----------
        coupling : a Coupling
        k : step index
        """
        for op in coupling.gets:
            op()
        for op in coupling.sets:
            op.transfer()
        for op in coupling.sets:
            op.send()
        coupling.drive(k)
        for op in coupling.gets:
            if op.inst.name not in coupling.rates:
                op()

    def program(self, coupling) -> list:
        """`exchange` as (opcode, transfer index) pairs (coupling: a Coupling)."""
        gets = [(GET, i) for i, op in enumerate(coupling.all_ops) if isinstance(op, Get)]
        sets = [i for i, op in enumerate(coupling.all_ops) if isinstance(op, Set)]
        again = [(GET, i) for i, op in enumerate(coupling.all_ops)
                 if isinstance(op, Get) and op.inst.name not in coupling.rates]
        return (gets + [(TRANSFER, i) for i in sets] + [(SEND, i) for i in sets]
                + [(DRIVE, None)] + again)


ALGORITHMS = {a.name: a for a in (GaussSeidel, Jacobi)}
"""Algorithm classes by the name the CLI and SSP runs use."""


def algorithm_named(name):
    """The algorithm for `name` ("gauss-seidel", "jacobi") or `name` itself
    if it already is an algorithm object; None if the name is unknown."""
    if isinstance(name, str):
        cls = ALGORITHMS.get(name)
        return cls() if cls is not None else None
    return name
