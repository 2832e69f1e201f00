"""A fixed-step co-simulation master for FMI 2.0 co-simulation FMUs.

Give it components (FMU files with instance names and start values) and
connections `"a.y" -> "b.u"` (Real, Integer or Boolean); `simulate` then

- checks the whole system before anything runs and reports every problem
  on a line of its own (see `validate`);
- computes communication points as t_k = t0 + k*h (no drift, FMPy #887);
  `clock="summed"` gives t_k = t_k-1 + h instead, the grid of engines that
  add up the step (ecos), to reproduce their results bit for bit;
- exchanges values with the algorithm asked for (`algorithms`):
  Gauss-Seidel resolves direct feedthrough exactly at every t_k; Jacobi is
  ecos's fixed-step algorithm, call for call;
- drives unconnected inputs from an `InputTable`;
- runs the steps in a compiled C loop (`step_loop`) where it can (a C
  compiler, an algorithm with a step program), else in Python, with the
  same rows and errors either way (`loop`);
- checks every value on a connection for NaN/infinity (`check_finite`);
- checks every fmi2 status: fmi2Error/fmi2Fatal raise CoSimulationError
  naming instance, FMI function, time and the FMU's own log, with the rows
  completed so far in `.result`; fmi2Discard stops cleanly (every FMU
  terminated) and raises StoppedEarly, also with the rows completed, unless
  the FMU asked to stop (fmi2Terminated): that is a normal end, the row of
  a step it completed is kept and a warning says who ended the run and
  when; Ctrl-C or SIGTERM stops after the current step (Interrupted, with
  the rows completed);
- streams the rows to `output_file` (CSV) as it goes (`recorder`: one
  chunk in memory), closing it with a `# stopped ...` line if the run
  stopped early; a write that fails stops the run the same way.

Row k holds every output read at t_k after the inputs at t_k were set
(FMPy's `simulate_fmu` records right after doStep instead: a direct
feedthrough output there shows the input of t_k-1, one row later).
It returns a NumPy structured array with a `time` field and one field per
recorded variable, `instance.variable`: by default every input and output
(with an output file, the file read back).
"""
from __future__ import annotations

import ctypes
import math
import signal
import threading
import warnings
from pathlib import Path
from typing import Callable, Sequence

import numpy as np
from fmpy.fmi2 import fmi2Boolean, fmi2LastSuccessfulTime, fmi2Real, fmi2Terminated

from .algorithms import ALGORITHMS, algorithm_named
from .clock import CLOCKS, Clock
from .coupling import Coupling
from .csv_files import CsvWriteError
from .errors import CoSimulationError, Interrupted, StoppedEarly
from .exchange import NonFiniteValue
from .inputs import InputTable
from .instance import FmuFailure, FmuInstance, FmuLibrary, release, shared_callbacks
from .model import Component, Connection
from .recorder import CHUNK, Recorder
from .status import Status, status_name
from .step_loop import CALL, DO_STEP, LOOPS, NON_FINITE, StepPlan, choose_loop
from .validate import check_system, step_count

__all__ = ["simulate", "CLOCKS", "PROGRESS_EVERY"]

PROGRESS_EVERY = 250
"""`progress(k)` is called after every step k that is a multiple of this."""


def simulate(components: Sequence[Component], connections: Sequence[Connection],
             stop_time: float, step: float = 1e-3, start_time: float = 0.0, *,
             algorithm="gauss-seidel", inputs: InputTable | None = None,
             record: Sequence[str] | None = None, output_file: Path | str | None = None,
             check_finite: bool = True, progress: Callable[[int], None] | None = None,
             clock: str = "exact", problems: Sequence[str] = (), loop: str = "auto",
             library: FmuLibrary | None = None,
             on_complete: Callable[[int], Path | None] | None = None) -> np.ndarray:
    """Co-simulate `components` coupled by `connections` with a fixed step.

    Parameters: components, Component list (their start_values are set
    before initialization); connections, Connection list; stop_time,
    start_time and step in s; algorithm, "gauss-seidel", "jacobi" or an
    algorithm object (see `algorithms`); inputs, an InputTable driving
    unconnected inputs; record, the names recorded (default: every input
    and output); output_file, a CSV file the rows stream to; check_finite,
    stop on NaN/inf on a Real connection; progress(k), called now and then
    with the number of steps done; clock, "exact" or "summed"; problems,
    lines found reading a system file, reported with the checks; loop,
    "auto" (the compiled step loop where it can run, else the Python one,
    see `step_loop`), "compiled" or "python", the same rows either way;
    library, an FmuLibrary keeping the FMUs loaded across runs (None: each
    FMU is unpacked and loaded for this run and removed after it);
    on_complete(rows), called once the output_file holds every row of a
    complete run and is closed, before it is read back (it may move
    the file: it returns the new path, else None).
    Returns: a structured array, `time` and one field per recorded name,
    rows t_0 ... t_N (fewer if an FMU asked to stop); with an output_file,
    the rows read back from it (see `recorder`). Raises CoSimulationError
    (StoppedEarly, Interrupted) with the completed rows in `.result`; a
    table too large for memory without an output file is refused up front.
    """
    chosen = algorithm_named(algorithm)
    if chosen is None:
        raise CoSimulationError(f"unknown algorithm '{algorithm}' (choose from {', '.join(ALGORITHMS)})")
    if clock not in CLOCKS:
        raise CoSimulationError(f"unknown clock '{clock}' (choose from {', '.join(CLOCKS)})")
    if loop not in LOOPS:
        raise CoSimulationError(f"unknown loop '{loop}' (choose from {', '.join(LOOPS)})")
    n_steps = step_count(start_time, stop_time, step)
    instances: dict[str, FmuInstance] = {}
    try:
        check_system(components, connections, instances, inputs, record, problems, library)
        compiled = choose_loop(loop, chosen)
        coupling = Coupling(instances, components, list(connections), chosen, inputs,
                            list(record) if record is not None else None, check_finite,
                            Clock(start_time, step, n_steps, clock))
        recorder = Recorder(n_steps + 1, coupling.columns, coupling.record_slots, output_file,
                            on_complete)
        return _execute(coupling, chosen, recorder, start_time, stop_time, step, n_steps,
                        progress, compiled)
    finally:
        for inst in instances.values():
            inst.free()
        release(instances)


def _execute(coupling: Coupling, algorithm, recorder: Recorder, start_time, stop_time, step,
             n_steps, progress, compiled) -> np.ndarray:
    """Instantiate, initialize, step to the stop time (in the compiled loop
    `compiled`, a step_loop library, or in Python if None); every failure
    ends in one of the master's exceptions carrying the rows recorded."""
    at = _At(start_time)
    interrupt = _Interrupt()
    callbacks = shared_callbacks(coupling.instances)
    components = coupling.components
    try:
        with interrupt:
            for comp in components:
                coupling.instances[comp.name].instantiate(callbacks)
            coupling.make_transfers()
            coupling.each("fmi2SetupExperiment", 0, 0.0, start_time, 1, stop_time)
            for comp in components:
                for name, value in comp.start_values.items():
                    coupling.instances[comp.name].set_start(name, value)
            coupling.each("fmi2EnterInitializationMode")
            coupling.drive(0)
            algorithm.initialize(coupling)
            for op in coupling.fixed:
                op()
            _record(coupling, recorder, 0, coupling.clock.times(0, 1)[0])
            plan = None if compiled is None else StepPlan(
                compiled, coupling, algorithm.program(coupling), recorder)
            if plan is None:
                ended = _steps(coupling, algorithm, recorder, step, n_steps, interrupt, progress,
                               at)
            else:
                ended = _compiled_steps(plan, recorder, step, n_steps, interrupt, progress, at)
            if ended:
                return _end(coupling, algorithm, recorder, ended, at.k, at.t, step)
            recorder.flush()
            if progress is not None:
                progress(n_steps)
            coupling.each("fmi2Terminate")
    except FmuFailure as exc:
        inst = exc.instance
        message = (f"{inst.name}: {exc.function} at t = {at.t:.6g} s returned "
                   f"{status_name(exc.status)}. FMU log: {inst.messages()}")
        if exc.status == Status.DISCARD:
            _terminate_quietly(coupling)
            raise StoppedEarly(f"stopped early: {message}", result=recorder.finish(message, start_time),
                               time=at.t) from None
        if exc.status >= Status.FATAL:
            inst.instantiated = False  # after fmi2Fatal the instance must not be freed
        raise CoSimulationError(message, result=recorder.finish(message, start_time),
                                time=at.t) from None
    except NonFiniteValue as exc:
        message = f"{exc} at t = {at.t:.6g} s"
        raise CoSimulationError(message, result=recorder.finish(message, start_time),
                                time=at.t) from None
    except CsvWriteError as exc:
        _terminate_quietly(coupling)
        message = f"{exc} at t = {at.t:.6g} s"
        raise CoSimulationError(message, result=recorder.finish(
            f"writing the file failed: {exc.reason}", start_time), time=at.t) from None
    except KeyboardInterrupt:
        name = signal.Signals(interrupt.signum).name
        reason = "interrupted" if interrupt.signum == signal.SIGINT else f"interrupted by {name}"
        raise Interrupted(f"{reason} at t = {at.t:.6g} s",
                          result=recorder.finish(reason, start_time), time=at.t,
                          signum=interrupt.signum) from None
    except BaseException:
        recorder.finish("the master failed", start_time)
        raise
    return recorder.finish(None, start_time)


class _At:
    """Where a run is: step index k and the communication point t (s) that
    reports name (the start of a doStep, the end of an exchange)."""

    def __init__(self, t: float):
        self.k, self.t = 0, t


def _record(coupling: Coupling, recorder: Recorder, k: int, t: float) -> None:
    """Record row k at t (s): read what no transfer reads, hand the row over."""
    coupling.read_extra()
    recorder.record(k, t, coupling.row)


def _do_steps(coupling: Coupling) -> list:
    """(instance, its raw fmi2DoStep, its fmi2Component) of each component
    of `coupling`, in the order they step."""
    return [(inst, inst.raw("fmi2DoStep"), inst.fmu.component)
            for inst in (coupling.instances[c.name] for c in coupling.components)]


def _steps(coupling: Coupling, algorithm, recorder: Recorder, step: float, n_steps: int,
           interrupt: "_Interrupt", progress, at: _At) -> list:
    """Steps 1 ... n_steps of `step` (s), a window of CHUNK points at a
    time: every doStep, the algorithm's exchange, the row; `at` follows
    where the run is, `interrupt` and `progress` as in simulate. Returns
    the FMUs that asked to stop (see `_step`) if one did, else []."""
    do_step = _do_steps(coupling)
    for first in range(1, n_steps + 1, CHUNK):
        window = coupling.clock.times(first - 1, first + CHUNK).tolist()
        for k in range(first, first + len(window) - 1):
            at.k, at.t = k, window[k - first]
            ended = _step(do_step, at.t, step)
            at.t = window[k - first + 1]
            if ended:
                return ended
            algorithm.exchange(coupling, k)
            _record(coupling, recorder, k, at.t)
            if interrupt.requested:
                raise KeyboardInterrupt
            if progress is not None and k % PROGRESS_EVERY == 0:
                progress(k)
    return []


def _step(do_step: list, t: float, step: float) -> list:
    """fmi2DoStep of every FMU from t over step (s); do_step holds (instance,
    its fmi2DoStep, its component). Returns [(instance, last successful
    time)] of the FMUs that asked to stop (fmi2Discard with fmi2Terminated);
    raises FmuFailure for any other status worse than fmi2Warning."""
    ended = []
    for inst, func, component in do_step:
        _stepped(inst, func(component, t, step, 1), t, ended)
    return ended


def _stepped(inst: FmuInstance, status: int, t: float, ended: list) -> None:
    """The doStep of `inst` from t (s) returned `status`: an FMU that asked
    to stop joins `ended` as (instance, last successful time); any other
    status worse than fmi2Warning raises FmuFailure."""
    if status > Status.WARNING:
        reached = _asked_to_stop(inst, t) if status == Status.DISCARD else None
        if reached is None:
            raise FmuFailure(inst, "fmi2DoStep", status)
        ended.append((inst, reached))


def _compiled_steps(plan: StepPlan, recorder: Recorder, step: float, n_steps: int,
                    interrupt: "_Interrupt", progress, at: _At) -> list:
    """Steps 1 ... n_steps of `step` (s) in the compiled loop `plan` (its
    coupling and algorithm program; recorder, interrupt, progress and at as
    in `_steps`), what `_steps` does in Python: the C loop returns at every
    multiple of PROGRESS_EVERY, when the recorder's table is full, after
    about step_loop.BUDGET s, or at a failure, which raises here what the
    Python loop raises (an FMU that asked to stop: returns [(instance,
    time reached)])."""
    first = 1
    while first <= n_steps:
        last = min(n_steps, -(-first // PROGRESS_EVERY) * PROGRESS_EVERY,
                   recorder.base + len(recorder.data) - 1)
        times = plan.coupling.clock.times(first - 1, last + 1)
        code = plan.run(first, last, times, step)
        k = plan.outcome.k  # the failing step, or the next one
        at.k, at.t = k - 1, float(times[k - first])
        failed = code in (CALL, NON_FINITE, DO_STEP)
        if failed:
            at.k, at.t = k, float(times[k - first + (code != DO_STEP)])
        recorder.advance(k, float(times[k - first]))
        if failed:
            return _failed(plan, code, float(times[k - first]), float(times[k - first + 1]),
                           step, at)
        if interrupt.requested:
            raise KeyboardInterrupt
        if progress is not None and (k - 1) % PROGRESS_EVERY == 0:
            progress(k - 1)
        first = k
    return []


def _failed(plan: StepPlan, code: int, t: float, t_k: float, step: float, at: _At) -> list:
    """The compiled loop stopped at a failure (`code`, plan.outcome says
    where) in the step from t to t_k (s) of `step` (s): raise what the
    Python loop raises; a doStep that asked to stop finishes the step's
    other doSteps, sets at.t to t_k and returns [(instance, time reached)]."""
    out = plan.outcome
    if code == DO_STEP:
        do_step = _do_steps(plan.coupling)
        ended: list = []
        _stepped(do_step[out.index][0], out.status, t, ended)
        ended += _step(do_step[out.index + 1:], t, step)
        at.t = t_k
        return ended
    transfer = plan.transfers[out.index]
    if code == CALL:
        raise FmuFailure(transfer.inst, transfer.function, out.status)
    source, target = transfer.labels[out.element]
    raise NonFiniteValue(source, target, float(transfer.region[out.element]))


def _asked_to_stop(inst: FmuInstance, t: float) -> float | None:
    """After a discarded doStep from t (s): the time the FMU reached if it
    asked to stop (fmi2GetBooleanStatus(fmi2Terminated) true), None if it did
    not or cannot say (the status query not implemented: not terminated).
    The time is fmi2LastSuccessfulTime, or t if the FMU cannot say."""
    flag = fmi2Boolean(0)
    status = inst.raw("fmi2GetBooleanStatus")(inst.fmu.component, fmi2Terminated,
                                              ctypes.byref(flag))
    if status > Status.WARNING or not flag.value:
        return None
    reached = fmi2Real(t)
    status = inst.raw("fmi2GetRealStatus")(inst.fmu.component, fmi2LastSuccessfulTime,
                                           ctypes.byref(reached))
    return reached.value if status <= Status.WARNING and math.isfinite(reached.value) else t


def _end(coupling: Coupling, algorithm, recorder: Recorder, ended: list, k: int, t_k: float,
         step: float) -> np.ndarray:
    """The run ends because the FMUs in `ended` ([(instance, time reached)])
    asked to stop during the step to t_k (k: step index; step, s): if every
    one of them reached t_k, the row at t_k is completed (their inputs are
    not set any more) and kept; then every FMU is terminated. Says who ended
    the run and when (a warning). Returns the rows recorded."""
    reached = min(t for _, t in ended)
    if reached >= t_k - 1e-9 * step:
        for inst, _ in ended:
            coupling.mute(inst.name)
        algorithm.exchange(coupling, k)
        _record(coupling, recorder, k, t_k)
    recorder.flush()
    _terminate_quietly(coupling)
    who = ", ".join(inst.name for inst, _ in ended)
    text = (f"{who} asked to stop at t = {reached:.9g} s (fmi2Terminated): the run ended "
            f"there, last row at t = {recorder.last_time(coupling.clock.start):.9g} s")
    warnings.warn(text, stacklevel=4)
    return recorder.finish(f"ended: {text}", coupling.clock.start, stopped=False)


def _terminate_quietly(coupling: Coupling) -> None:
    """fmi2Terminate every instance after a discard, whatever it returns."""
    for inst in coupling.instances.values():
        if inst.instantiated:
            inst.raw("fmi2Terminate")(inst.fmu.component)


class _Interrupt:
    """While active (main thread only), Ctrl-C (SIGINT) or SIGTERM asks the
    run to stop after the current step instead of raising inside an FMU; a
    second one raises at once. `signum` is the signal received."""

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self):
        self.requested = False
        self.signum = signal.SIGINT
        self.previous: dict = {}

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested, self.signum = True, signum

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = {s: signal.signal(s, self._handler) for s in self.SIGNALS}
        return self

    def __exit__(self, *exc):
        for signum, previous in self.previous.items():
            signal.signal(signum, previous if previous is not None else signal.SIG_DFL)
        return False
