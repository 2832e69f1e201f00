"""The compiled step loop: the per-step work of a run in a small C loop.

The master builds a `StepPlan` once per run (after initialization): the
FMUs' fmi2DoStep (FMI 3.0: fmi3DoStep) pointers and component handles,
every transfer of the coupling (its fmi2Get/Set<Type> pointer, value
references, row slice, Integer/Boolean buffer, connected row slots; of an
FMI 3.0 FMU its fmi3Get/Set<Type>, arrays and element places, see
`exchange`), the algorithm's exchange as
a program of opcodes, the table-driven sets, the extra gets and the
recorded slots. `StepPlan.run` then does steps first ... last in C
(step_loop.c), writing the rows straight into the recorder's table, and
returns at the last step, after about BUDGET seconds, or at the first
failing status or non-finite value with the step and the call, so that
the master raises what its Python loop raises.

An algorithm describes its exchange after the step to t_k with a method
`program(coupling)` returning (opcode, transfer) pairs: GET i (read, the
row receives the values), TRANSFER i (copy the connected outputs' values
into set i's slice, checking them), SEND i (fmi2Set<Type> of the slice),
SET i (TRANSFER then SEND), DRIVE (the table-driven inputs at t_k; its
transfer is None); i is an index into `coupling.ops`.

The C is compiled on first use (`compiler.cached_library`, which checks
the digest of what it returns); where it cannot be (no compiler, a failed
or too long compile, a cache folder that is not private, a library that
does not load or lacks mgsta_run), `choose_loop` says so once, in a
warning, and the master runs its Python loop.
"""
from __future__ import annotations

import ctypes
import warnings
from pathlib import Path

import numpy as np

from .compiler import CompileError, cache_dir, cached_library, compiler
from .errors import CoSimulationError

__all__ = ["GET", "TRANSFER", "SEND", "SET", "DRIVE", "LOOPS", "BUDGET", "StepPlan", "library",
           "choose_loop", "Outcome"]

GET, TRANSFER, SEND, SET, DRIVE = "GET", "TRANSFER", "SEND", "SET", "DRIVE"
_OPCODES = {GET: 0, TRANSFER: 1, SEND: 2, SET: 3, DRIVE: 4}
LOOPS = ("auto", "compiled", "python")
"""auto: compiled where it can be, else Python; compiled: refuse otherwise."""
BUDGET = 0.05
"""Seconds the C loop runs before handing back to Python (Ctrl-C, flushes)."""
SOURCE = Path(__file__).with_name("step_loop.c")

DONE, DO_STEP, CALL, NON_FINITE, BUDGET_SPENT = range(5)
"""What `StepPlan.run` returns: all steps done, a doStep failed, a get or
set failed, a non-finite connected value, the time budget spent."""


class _Transfer(ctypes.Structure):
    _fields_ = [("func", ctypes.c_void_p), ("component", ctypes.c_void_p),
                ("vr", ctypes.c_void_p), ("n", ctypes.c_size_t), ("region", ctypes.c_void_p),
                ("typed", ctypes.c_void_p), ("sources", ctypes.c_void_p), ("check", ctypes.c_int),
                ("owner", ctypes.c_int), ("fmi3", ctypes.c_int), ("elem", ctypes.c_int),
                ("values", ctypes.c_void_p), ("place", ctypes.c_void_p),
                ("n_calls", ctypes.c_size_t), ("count", ctypes.c_void_p), ("at", ctypes.c_void_p),
                ("size", ctypes.c_void_p)]


class _Plan(ctypes.Structure):
    _fields_ = [("n_fmus", ctypes.c_int), ("do_step", ctypes.c_void_p),
                ("components", ctypes.c_void_p), ("transfers", ctypes.c_void_p),
                ("n_program", ctypes.c_int), ("program", ctypes.c_void_p),
                ("n_driven", ctypes.c_int), ("driven", ctypes.c_void_p),
                ("drive_values", ctypes.c_void_p), ("n_extra", ctypes.c_int),
                ("extra", ctypes.c_void_p), ("row", ctypes.c_void_p), ("n_slots", ctypes.c_int),
                ("slots", ctypes.c_void_p), ("table", ctypes.c_void_p), ("base", ctypes.c_long),
                ("rates", ctypes.c_void_p), ("n_steps", ctypes.c_long),
                ("record_every", ctypes.c_long), ("drive_masks", ctypes.c_void_p),
                ("rt_factor", ctypes.c_double), ("rt_origin", ctypes.c_double),
                ("t0", ctypes.c_double), ("slack", ctypes.c_void_p), ("wake", ctypes.c_void_p),
                ("fmi3", ctypes.c_void_p)]


class Outcome(ctypes.Structure):
    """Where `StepPlan.run` stopped: k, the failing or next step; index,
    the FMU (a doStep) or transfer (a get or set) that failed; status, the
    fmi2Status it returned; element, the position of a non-finite value;
    of an FMI 3.0 doStep, its terminateSimulation, earlyReturn and
    lastSuccessfulTime (s)."""

    _fields_ = [("k", ctypes.c_long), ("index", ctypes.c_int), ("status", ctypes.c_int),
                ("element", ctypes.c_long), ("terminate", ctypes.c_int), ("early", ctypes.c_int),
                ("reached", ctypes.c_double)]


_ELEMENTS = {"Real": 0, "Integer": 1, "Boolean": 2}
"""A transfer's type -> the element code of its FMI 3.0 values (step_loop.c's ELEM_*)."""

_LOADED: dict = {}  # (compiler, cache folder) -> (CDLL or None, why not)


def library():
    """The compiled step loop for the current compiler and cache folder: (a
    ctypes CDLL, which releases the GIL while it runs, the pythonfmu binaries
    take it themselves; None) or (None, why it cannot be compiled)."""
    key = (compiler(), str(cache_dir()))
    if key not in _LOADED:
        try:
            path = cached_library(SOURCE)
            lib = ctypes.CDLL(str(path))
            run = lib.mgsta_run
        except (CompileError, OSError) as exc:
            _LOADED[key] = (None, str(exc))
        except AttributeError:
            _LOADED[key] = (None, f"{path} has no function mgsta_run")
        else:
            run.argtypes = [ctypes.POINTER(_Plan), ctypes.c_long, ctypes.c_long,
                            ctypes.c_void_p, ctypes.c_double, ctypes.c_double,
                            ctypes.POINTER(Outcome)]
            run.restype = ctypes.c_int
            lib.mgsta_now.argtypes, lib.mgsta_now.restype = [], ctypes.c_double
            _LOADED[key] = (lib, None)
    return _LOADED[key]


def choose_loop(loop: str, algorithm):
    """The compiled loop's library for a run, or None for the Python loop.

    "auto" says once (a warning) that the C cannot be compiled. The master
    checks `loop` and asks once the system passed its checks (a bad system
    compiles nothing).

    Parameters
    ----------
    loop : one of LOOPS
    algorithm : the run's algorithm object (the compiled loop needs its `program`)

    Returns
    -------
    the CDLL or None

    Raises
    ------
    CoSimulationError
        with "compiled", where the compiled loop cannot run
    """
    if loop == "python":
        return None
    if not callable(getattr(algorithm, "program", None)):
        if loop == "compiled":
            raise CoSimulationError(f"loop 'compiled': the algorithm {type(algorithm).__name__} "
                                    f"has no step program (program(coupling))")
        return None
    lib, why = library()
    if lib is None:
        if loop == "compiled":
            raise CoSimulationError(f"loop 'compiled': the compiled step loop is not "
                                    f"available ({why})")
        if why not in _WARNED:
            _WARNED.add(why)
            warnings.warn(f"the compiled step loop is not available ({why}): running the "
                          f"Python step loop", stacklevel=3)
    return lib


_WARNED: set = set()


def _address(func) -> int:
    """The address of a ctypes function."""
    return ctypes.cast(func, ctypes.c_void_p).value


def _ints(values, ctype=ctypes.c_int):
    """A ctypes array of `values` (kept alive by the caller).

    Parameters
    ----------
    values : the integers (or addresses)
    ctype : the element type, default ctypes.c_int
    """
    return (ctype * max(len(values), 1))(*values)


class StepPlan:
    """The flat plan of one run for the C loop (see the module's docstring)."""

    def __init__(self, lib, coupling, program, recorder, record_every: int = 1, pacer=None):
        """Lay out the run's transfers, program and table for the C loop.

        Parameters
        ----------
        lib : library()
        coupling : the run's Coupling (transfers made)
        program : the algorithm's (opcode, transfer index) pairs
        recorder : the run's Recorder (the C loop writes the rows into its table)
        record_every : a row every record_every-th point (and at t_N), default 1
        pacer : the run's pacing.Pacer, or None (as fast as it goes)
        """
        self.lib, self.coupling, self.recorder, self.pacer = lib, coupling, recorder, pacer
        insts = [coupling.instances[c.name] for c in coupling.components]
        ops = coupling.all_ops
        self.transfers = ops + [op for op, _ in coupling.driven] + coupling.all_extra
        driven = range(len(ops), len(ops) + len(coupling.driven))
        extra = range(driven.stop, len(self.transfers))
        index = {c.name: i for i, c in enumerate(coupling.components)}
        gated = [index[t.inst.name] if t.inst.name in coupling.rates else -1 for t in ops]
        owners = gated + [-1] * len(driven) + [
            index[t.inst.name] if t.inst.name in coupling.rates else -1 for t in coupling.all_extra]
        self._keep = [self._transfer(t, o) for t, o in zip(self.transfers, owners)]
        self._structs = (_Transfer * max(len(self.transfers), 1))(*self._keep)
        code = [x for op, index in program for x in (_OPCODES[op], -1 if index is None else index)]
        self._arrays = dict(
            do_step=_ints([_address(i.raw(f"{i.prefix}DoStep")) for i in insts],
                          ctypes.c_void_p),
            fmi3=_ints([int(i.prefix == "fmi3") for i in insts]),
            components=_ints([i.fmu.component for i in insts], ctypes.c_void_p),
            program=_ints(code), driven=_ints(list(driven)), extra=_ints(list(extra)),
            slots=_ints(list(recorder.slots), ctypes.c_ssize_t),
            values=(ctypes.c_void_p * max(len(driven), 1))(),
            masks=(ctypes.c_void_p * max(len(driven), 1))(),
            rates=_ints([coupling.rates.get(c.name, 1) for c in coupling.components]))
        a = self._arrays
        self.plan = _Plan(len(insts), ctypes.addressof(a["do_step"]),
                          ctypes.addressof(a["components"]), ctypes.addressof(self._structs),
                          len(program), ctypes.addressof(a["program"]), len(driven),
                          ctypes.addressof(a["driven"]), ctypes.addressof(a["values"]),
                          len(extra), ctypes.addressof(a["extra"]), coupling.row.ctypes.data,
                          len(recorder.slots), ctypes.addressof(a["slots"]), 0, 0,
                          ctypes.addressof(a["rates"]), coupling.clock.n_steps, record_every,
                          ctypes.addressof(a["masks"]),
                          0.0 if pacer is None else pacer.factor, 0.0,
                          float(coupling.clock.start), None, None, ctypes.addressof(a["fmi3"]))
        self.outcome = Outcome()

    @staticmethod
    def _transfer(t, owner: int) -> _Transfer:
        """The C description of transfer `t` (an exchange.Get or Set).

        Parameters
        ----------
        t : the transfer
        owner : the index of the FMU whose rate gates it, -1 for none
        """
        sources = getattr(t, "sources", None)
        fmi3 = t.calls is not None
        return _Transfer(_address(t.func), t.component, ctypes.addressof(t.vr), t.n,
                         t.region.ctypes.data,
                         None if t.typed is None or fmi3 else ctypes.addressof(t.buffer),
                         None if sources is None else sources.ctypes.data,
                         int(bool(getattr(t, "check", False))), owner, int(fmi3),
                         _ELEMENTS.get(t.type, 0), ctypes.addressof(t.buffer) if fmi3 else None,
                         t.place.ctypes.data if fmi3 else None, len(t.calls) if fmi3 else 0,
                         t.count.ctypes.data if fmi3 else None, t.at.ctypes.data if fmi3 else None,
                         t.size.ctypes.data if fmi3 else None)

    def run(self, first: int, last: int, times: np.ndarray, step: float) -> int:
        """Steps first ... last in the C loop; `outcome` says where it returned.

        Parameters
        ----------
        first, last : step indices
        times : t_first-1 ... t_last, s
        step : the step, s

        Returns
        -------
        DONE, DO_STEP, CALL, NON_FINITE or BUDGET_SPENT
        """
        drive = self.coupling.drive_values(first, times[1:])
        masks = self.coupling.drive_masks(first, len(times) - 1)
        for d, (values, mask) in enumerate(zip(drive, masks)):
            self._arrays["values"][d] = values.ctypes.data
            self._arrays["masks"][d] = None if mask is None else mask.ctypes.data
        self.plan.table = self.recorder.data.ctypes.data
        self.plan.base = self.recorder.base
        if self.pacer is not None:
            slack, wake = self.pacer.window(len(times) - 1)
            self.plan.rt_origin = self.pacer.origin
            self.plan.slack, self.plan.wake = slack.ctypes.data, wake.ctypes.data
        code = self.lib.mgsta_run(ctypes.byref(self.plan), first, last, times.ctypes.data, step,
                                  BUDGET, ctypes.byref(self.outcome))
        if self.pacer is not None:
            self.pacer.done(self.outcome.k - first)
        return code
