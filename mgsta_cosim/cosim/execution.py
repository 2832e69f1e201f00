"""One run of a system as an object (as OSP libcosim's `execution`).

An `Execution` holds what a run carries from its first call to its last:
the FMU instances, the plan (the algorithm and the coupling it schedules),
the clock, the recorder and where the run is. `run` goes through its
stages, each a method: `setup` (the checks, the coupling, the recorder),
`instantiate`, `initialize`, the steps (`python_steps` or
`compiled_steps`), `stop` (fmi2Terminate) and `cleanup` (every instance
freed, every FMU released). `master.simulate` is the one call building it.
"""
from __future__ import annotations

import ctypes
import math
import signal
import threading
import warnings
from typing import Sequence

import numpy as np
from fmpy.fmi2 import fmi2Boolean, fmi2LastSuccessfulTime, fmi2Real, fmi2Terminated

from .algorithms import ALGORITHMS, algorithm_named
from .clock import CLOCKS, Clock
from .coupling import Coupling
from .csv_files import CsvWriteError
from .errors import CoSimulationError, Interrupted, StoppedEarly
from .exchange import NonFiniteValue
from .instance import FmuFailure, FmuInstance, release, shared_callbacks
from .model import Component, Connection
from .options import RunOptions
from .recorder import CHUNK, Recorder
from .status import Status, status_name
from .step_loop import CALL, DO_STEP, LOOPS, NON_FINITE, StepPlan, choose_loop
from .validate import check_system, step_count

__all__ = ["Execution", "PROGRESS_EVERY"]

PROGRESS_EVERY = 250
"""`progress(k, n)` is called after every step k that is a multiple of this
(and after initialization, k = 0, and at the end, k = n)."""


class Execution:
    """One fixed-step run of components coupled by connections.

    Attributes
    ----------
    components, connections, options : as given (options: a RunOptions)
    algorithm : the algorithm object
    clock : the Clock of t_0 ... t_N (`clock.n_steps`, N: the one count of the run's steps)
    instances : name -> FmuInstance
    coupling, recorder, compiled : made by `setup` (compiled: the step_loop
        library, None: the Python loop)
    k, t : where the run is: the step index and the communication point t (s)
        that reports name (the start of a doStep, the end of an exchange)
    """

    def __init__(self, components: Sequence[Component], connections: Sequence[Connection],
                 options: RunOptions, problems: Sequence[str] = ()):
        """Check the options and make the run's clock.

        Parameters
        ----------
        components : the Component list (their start_values are set before initialization)
        connections : the Connection list
        options : the run's RunOptions (start_time None: 0)
        problems : lines found reading a system file, reported with the checks

        Raises
        ------
        CoSimulationError
            for an unknown algorithm, clock or loop, or no stop time
        """
        self.algorithm = algorithm_named(options.algorithm)
        if self.algorithm is None:
            raise CoSimulationError(f"unknown algorithm '{options.algorithm}' "
                                    f"(choose from {', '.join(ALGORITHMS)})")
        if options.clock not in CLOCKS:
            raise CoSimulationError(f"unknown clock '{options.clock}' "
                                    f"(choose from {', '.join(CLOCKS)})")
        if options.loop not in LOOPS:
            raise CoSimulationError(f"unknown loop '{options.loop}' "
                                    f"(choose from {', '.join(LOOPS)})")
        if options.stop_time is None:
            raise CoSimulationError("no stop time given")
        start = 0.0 if options.start_time is None else options.start_time
        self.clock = Clock(start, options.step, step_count(start, options.stop_time, options.step),
                           options.clock)
        self.components, self.connections = list(components), list(connections)
        self.options, self.problems = options, problems
        self.instances: dict[str, FmuInstance] = {}
        self.coupling: Coupling | None = None
        self.recorder: Recorder | None = None
        self.compiled = None
        self.k, self.t = 0, start
        self._interrupt = _Interrupt()

    def run(self) -> np.ndarray:
        """The whole run: setup, execute, cleanup (whatever happens).

        Returns
        -------
        a structured array, `time` and one field per recorded name, rows t_0 ...
        t_N (fewer if an FMU asked to stop); with an output_file, the rows read
        back from it (see `recorder`)

        Raises
        ------
        CoSimulationError
            (StoppedEarly, Interrupted) with the completed rows in `.result`
        """
        try:
            self.setup()
            return self.execute()
        finally:
            self.cleanup()

    def setup(self) -> None:
        """Check the system (every problem on a line of its own, the FMUs
        loaded into `instances`), choose the step loop, make the coupling
        and the recorder (a table too large for memory without an output
        file is refused here)."""
        o = self.options
        check_system(self.components, self.connections, self.instances, o.inputs, o.record,
                     self.problems, o.library)
        self.compiled = choose_loop(o.loop, self.algorithm)
        self.coupling = Coupling(self.instances, self.components, self.connections,
                                 self.algorithm, o.inputs,
                                 list(o.record) if o.record is not None else None,
                                 o.check_finite, self.clock)
        self.recorder = Recorder(self.clock.n_steps + 1, self.coupling.columns,
                                 self.coupling.record_slots, o.output_file, o.on_complete)

    def execute(self) -> np.ndarray:
        """Instantiate, initialize, step to the stop time, stop; every
        failure ends in one of the master's exceptions carrying the rows
        recorded. Returns the rows (see `run`)."""
        recorder, start = self.recorder, self.clock.start
        try:
            with self._interrupt:
                self.instantiate()
                self.initialize()
                ended = self.python_steps() if self.compiled is None else self.compiled_steps()
                if ended:
                    return self._end(ended)
                recorder.flush()
                self._progress(self.clock.n_steps)
                self.stop()
        except FmuFailure as exc:
            inst = exc.instance
            message = (f"{inst.name}: {exc.function} at t = {self.t:.6g} s returned "
                       f"{status_name(exc.status)}. FMU log: {inst.messages()}")
            if exc.status == Status.DISCARD:
                self._terminate_quietly()
                raise StoppedEarly(f"stopped early: {message}",
                                   result=recorder.finish(message, start), time=self.t) from None
            if exc.status >= Status.FATAL:
                inst.instantiated = False  # after fmi2Fatal the instance must not be freed
            raise CoSimulationError(message, result=recorder.finish(message, start),
                                    time=self.t) from None
        except NonFiniteValue as exc:
            message = f"{exc} at t = {self.t:.6g} s"
            raise CoSimulationError(message, result=recorder.finish(message, start),
                                    time=self.t) from None
        except CsvWriteError as exc:
            self._terminate_quietly()
            message = f"{exc} at t = {self.t:.6g} s"
            raise CoSimulationError(message, result=recorder.finish(
                f"writing the file failed: {exc.reason}", start), time=self.t) from None
        except KeyboardInterrupt:
            signum = self._interrupt.signum
            reason = ("interrupted" if signum == signal.SIGINT
                      else f"interrupted by {signal.Signals(signum).name}")
            raise Interrupted(f"{reason} at t = {self.t:.6g} s",
                              result=recorder.finish(reason, start), time=self.t,
                              signum=signum) from None
        except BaseException:
            recorder.finish("the master failed", start)
            raise
        return recorder.finish(None, start)

    def instantiate(self) -> None:
        """fmi2Instantiate every component (one set of callbacks), then the
        coupling's batched transfers."""
        callbacks = shared_callbacks(self.instances)
        for comp in self.components:
            self.instances[comp.name].instantiate(callbacks)
        self.coupling.make_transfers()

    def initialize(self) -> None:
        """fmi2SetupExperiment from the start to the stop time, the start
        values, initialization mode with the inputs at t_0 and the
        algorithm's initial exchange; records row 0 and reports progress 0."""
        coupling, o = self.coupling, self.options
        coupling.each("fmi2SetupExperiment", 0, 0.0, self.clock.start, 1, o.stop_time)
        for comp in self.components:
            for name, value in comp.start_values.items():
                self.instances[comp.name].set_start(name, value)
        coupling.each("fmi2EnterInitializationMode")
        coupling.drive(0)
        self.algorithm.initialize(coupling)
        for op in coupling.fixed:
            op()
        self._record(0, self.clock.times(0, 1)[0])
        self._progress(0)

    def python_steps(self) -> list:
        """Steps 1 ... N in Python, a window of CHUNK points at a time:
        every doStep, the algorithm's exchange, the row. Returns the FMUs
        that asked to stop ([(instance, time reached)], see `_stepped`)
        if one did, else []."""
        do_step, step, n_steps = self._do_steps(), self.clock.step, self.clock.n_steps
        for first in range(1, n_steps + 1, CHUNK):
            window = self.clock.times(first - 1, first + CHUNK).tolist()
            for k in range(first, first + len(window) - 1):
                self.k, self.t = k, window[k - first]
                ended = _step(do_step, self.t, step)
                self.t = window[k - first + 1]
                if ended:
                    return ended
                self.algorithm.exchange(self.coupling, k)
                self._record(k, self.t)
                if self._interrupt.requested:
                    raise KeyboardInterrupt
                if k % PROGRESS_EVERY == 0:
                    self._progress(k)
        return []

    def compiled_steps(self) -> list:
        """Steps 1 ... N in the compiled loop, what `python_steps` does:
        the C loop returns at every multiple of PROGRESS_EVERY, when the
        recorder's table is full, after about step_loop.BUDGET s, or at a
        failure, which raises here what the Python loop raises (an FMU
        that asked to stop: returns [(instance, time reached)])."""
        plan = StepPlan(self.compiled, self.coupling, self.algorithm.program(self.coupling),
                        self.recorder)
        recorder, n_steps = self.recorder, self.clock.n_steps
        first = 1
        while first <= n_steps:
            last = min(n_steps, -(-first // PROGRESS_EVERY) * PROGRESS_EVERY,
                       recorder.base + len(recorder.data) - 1)
            times = self.clock.times(first - 1, last + 1)
            code = plan.run(first, last, times, self.clock.step)
            k = plan.outcome.k  # the failing step, or the next one
            self.k, self.t = k - 1, float(times[k - first])
            failed = code in (CALL, NON_FINITE, DO_STEP)
            if failed:
                self.k, self.t = k, float(times[k - first + (code != DO_STEP)])
            recorder.advance(k, float(times[k - first]))
            if failed:
                return self._compiled_failure(plan, code, times[k - first:k - first + 2])
            if self._interrupt.requested:
                raise KeyboardInterrupt
            if (k - 1) % PROGRESS_EVERY == 0:
                self._progress(k - 1)
            first = k
        return []

    def stop(self) -> None:
        """fmi2Terminate every instance (a run that reached its stop time)."""
        self.coupling.each("fmi2Terminate")

    def cleanup(self) -> None:
        """Free every instance and release the FMUs (each FMU unpacked for
        this run is removed; those of a library stay loaded)."""
        for inst in self.instances.values():
            inst.free()
        release(self.instances)

    def _progress(self, k: int) -> None:
        """Report step k of the clock's N to options.progress, if any."""
        if self.options.progress is not None:
            self.options.progress(k, self.clock.n_steps)

    def _record(self, k: int, t: float) -> None:
        """Record row k at t: read what no transfer reads, hand the row over.

        Parameters
        ----------
        k : the row's step index
        t : its communication point, s
        """
        self.coupling.read_extra()
        self.recorder.record(k, t, self.coupling.row)

    def _do_steps(self) -> list:
        """(instance, its raw fmi2DoStep, its fmi2Component) of each
        component, in the order they step."""
        return [(inst, inst.raw("fmi2DoStep"), inst.fmu.component)
                for inst in (self.instances[c.name] for c in self.components)]

    def _compiled_failure(self, plan: StepPlan, code: int, times: np.ndarray) -> list:
        """The compiled loop stopped at a failure: raise what the Python loop raises.

        A doStep that asked to stop finishes the step's other doSteps, sets t to
        times[1] and returns [(instance, time reached)].

        Parameters
        ----------
        plan : the compiled loop's StepPlan; plan.outcome says where it stopped
        code : the failure's code
        times : the step's start and end, times[0] and times[1], s
        """
        out = plan.outcome
        if code == DO_STEP:
            do_step, t = self._do_steps(), float(times[0])
            ended: list = []
            _stepped(do_step[out.index][0], out.status, t, ended)
            ended += _step(do_step[out.index + 1:], t, self.clock.step)
            self.t = float(times[1])
            return ended
        transfer = plan.transfers[out.index]
        if code == CALL:
            raise FmuFailure(transfer.inst, transfer.function, out.status)
        source, target = transfer.labels[out.element]
        raise NonFiniteValue(source, target, float(transfer.region[out.element]))

    def _end(self, ended: list) -> np.ndarray:
        """The run ends because the FMUs in `ended` ([(instance, time
        reached)]) asked to stop during step k (to t): if every one of them
        reached t, the row at t is completed (their inputs are not set any
        more) and kept; then every FMU is terminated. Says who ended the
        run and when (a warning). Returns the rows recorded."""
        coupling, recorder = self.coupling, self.recorder
        reached = min(t for _, t in ended)
        if reached >= self.t - 1e-9 * self.clock.step:
            for inst, _ in ended:
                coupling.mute(inst.name)
            self.algorithm.exchange(coupling, self.k)
            self._record(self.k, self.t)
        recorder.flush()
        self._terminate_quietly()
        who = ", ".join(inst.name for inst, _ in ended)
        text = (f"{who} asked to stop at t = {reached:.9g} s (fmi2Terminated): the run ended "
                f"there, last row at t = {recorder.last_time(self.clock.start):.9g} s")
        warnings.warn(text, stacklevel=5)  # the caller of master.simulate
        return recorder.finish(f"ended: {text}", self.clock.start, stopped=False)

    def _terminate_quietly(self) -> None:
        """fmi2Terminate every instance after a discard, whatever it returns."""
        for inst in self.instances.values():
            if inst.instantiated:
                inst.raw("fmi2Terminate")(inst.fmu.component)


def _step(do_step: list, t: float, step: float) -> list:
    """fmi2DoStep of every FMU from t over step.

    Parameters
    ----------
    do_step : (instance, its fmi2DoStep, its component) of each FMU
    t : the step's start, s
    step : the step, s

    Returns
    -------
    [(instance, last successful time)] of the FMUs that asked to stop
    (fmi2Discard with fmi2Terminated)

    Raises
    ------
    FmuFailure
        for any other status worse than fmi2Warning
    """
    ended = []
    for inst, func, component in do_step:
        _stepped(inst, func(component, t, step, 1), t, ended)
    return ended


def _stepped(inst: FmuInstance, status: int, t: float, ended: list) -> None:
    """Handle the `status` the doStep of `inst` from t returned.

    An FMU that asked to stop joins `ended` as (instance, last successful time).

    Parameters
    ----------
    inst : the FmuInstance
    status : what its fmi2DoStep returned
    t : the step's start, s
    ended : the FMUs that asked to stop, appended to

    Raises
    ------
    FmuFailure
        for any other status worse than fmi2Warning
    """
    if status > Status.WARNING:
        reached = _asked_to_stop(inst, t) if status == Status.DISCARD else None
        if reached is None:
            raise FmuFailure(inst, "fmi2DoStep", status)
        ended.append((inst, reached))


def _asked_to_stop(inst: FmuInstance, t: float) -> float | None:
    """After a discarded doStep: the time the FMU reached if it asked to stop, else None.

    Asked to stop: fmi2GetBooleanStatus(fmi2Terminated) true; None if it did not
    or cannot say (the status query not implemented: not terminated). The time
    is fmi2LastSuccessfulTime, or t if the FMU cannot say.

    Parameters
    ----------
    inst : the FmuInstance
    t : the discarded step's start, s
    """
    flag = fmi2Boolean(0)
    status = inst.raw("fmi2GetBooleanStatus")(inst.fmu.component, fmi2Terminated,
                                              ctypes.byref(flag))
    if status > Status.WARNING or not flag.value:
        return None
    reached = fmi2Real(t)
    status = inst.raw("fmi2GetRealStatus")(inst.fmu.component, fmi2LastSuccessfulTime,
                                           ctypes.byref(reached))
    return reached.value if status <= Status.WARNING and math.isfinite(reached.value) else t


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
        """The signal handler: the first signal asks to stop, a second raises KeyboardInterrupt.

        Parameters
        ----------
        signum : the signal received
        frame : unused
        """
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
