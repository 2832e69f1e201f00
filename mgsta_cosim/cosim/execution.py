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

import numbers
import signal
import threading
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Sequence

import numpy as np

from .algorithms import ALGORITHMS, algorithm_named
from .clock import CLOCKS, Clock
from .coupling import Coupling
from .csv_files import CsvWriteError
from .errors import CoSimulationError, Interrupted, StoppedEarly
from .events import Events, read_events
from .exchange import NonFiniteValue
from .instance import FmuFailure, FmuInstance, release, shared_callbacks
from .model import Component, Connection
from .options import RunOptions
from .pacing import Pacer, check_factor
from .recorder import CHUNK, Recorder
from .status import Status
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
    events : the run's Events, or None
    every : a row every `every`-th point (and at t_N)
    pacer : the real-time Pacer, or None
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
            for an unknown algorithm, clock or loop, no stop time, a bad
            record_every, rate or real-time factor, a bad events file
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
        self.every = _whole(options.record_every, "record_every")
        self.components = _with_rates(components, options.rates or {})
        self.connections = list(connections)
        self.options, self.problems = options, problems
        given = options.events
        self.events = read_events(given) if isinstance(given, (str, Path)) else given
        if self.events is not None and not isinstance(self.events, Events):
            raise CoSimulationError(f"events must be an Events or the path of an events file, "
                                    f"got {type(given).__name__}")
        self.pacer = None
        if options.real_time is not None:
            try:
                check_factor(options.real_time)
            except ValueError as exc:
                raise CoSimulationError(str(exc)) from None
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
                     self.problems, o.library, self.events)
        self.compiled = choose_loop(o.loop, self.algorithm)
        self.coupling = Coupling(self.instances, self.components, self.connections,
                                 self.algorithm, o.inputs,
                                 list(o.record) if o.record is not None else None,
                                 o.check_finite, self.clock, self.events)
        self.recorder = Recorder(self._rows_through(self.clock.n_steps), self.coupling.columns,
                                 self.coupling.record_slots, o.output_file, o.on_complete)
        if o.real_time is not None:
            clock = self.compiled.mgsta_now if self.compiled is not None else None
            self.pacer = Pacer(o.real_time, self.clock.start, *([clock] if clock else []))

    def execute(self) -> np.ndarray:
        """Instantiate, initialize, step to the stop time, stop; every
        failure ends in one of the master's exceptions carrying the rows
        recorded. Returns the rows (see `run`)."""
        recorder, start = self.recorder, self.clock.start
        try:
            with self._interrupt, _Reporting(self.pacer, self.options.on_pacing):
                self.instantiate()
                self.initialize()
                if self.pacer is not None:
                    self.pacer.begin()
                ended = self.python_steps() if self.compiled is None else self.compiled_steps()
                if ended:
                    return self._end(ended)
                recorder.flush()
                self._progress(self.clock.n_steps)
                self.stop()
        except FmuFailure as exc:
            inst = exc.instance
            message = (f"{inst.name}: {exc.function} at t = {self.t:.6g} s {exc.outcome}. "
                       f"FMU log: {inst.messages()}")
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
        """Instantiate every component (FMI 2.0: one set of callbacks), then the
        coupling's batched transfers."""
        callbacks = shared_callbacks(self.instances)
        for comp in self.components:
            self.instances[comp.name].instantiate(callbacks)
        self.coupling.make_transfers()

    def initialize(self) -> None:
        """The experiment from the start to the stop time (fmi2SetupExperiment;
        FMI 3.0 gives it on entering initialization mode), the start values, initialization mode with the inputs at t_0 and the
        algorithm's initial exchange; records row 0 and reports progress 0."""
        coupling, o = self.coupling, self.options
        coupling.each("setup_experiment", self.clock.start, o.stop_time)
        for comp in self.components:
            for name, value in comp.start_values.items():
                self.instances[comp.name].set_start(name, value)
        coupling.each("enter_initialization")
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
        do_step, n_steps, pacer = self._do_steps(), self.clock.n_steps, self.pacer
        # one rate: every FMU steps at every point, over h
        every_step = None if self.coupling.rates else self._due_steps(do_step, 1)
        for first in range(1, n_steps + 1, CHUNK):
            window = self.clock.times(first - 1, first + CHUNK).tolist()
            for k in range(first, first + len(window) - 1):
                self.k, self.t = k, window[k - first]
                ended = _step(every_step or self._due_steps(do_step, k), self.t)
                self.t = window[k - first + 1]
                if ended:
                    return ended
                self.coupling.at(k)
                self.algorithm.exchange(self.coupling, k)
                self._record(k, self.t)
                if pacer is not None:
                    pacer.wait(self.t)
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
                        self.recorder, self.every, self.pacer)
        recorder, n_steps, every = self.recorder, self.clock.n_steps, self.every
        first = 1
        while first <= n_steps:
            last = min(n_steps, -(-first // PROGRESS_EVERY) * PROGRESS_EVERY,
                       (recorder.base + len(recorder.data) - 1) * every)
            times = self.clock.times(first - 1, last + 1)
            code = plan.run(first, last, times, self.clock.step)
            k = plan.outcome.k  # the failing step, or the next one
            self.k, self.t = k - 1, float(times[k - first])
            failed = code in (CALL, NON_FINITE, DO_STEP)
            if failed:
                self.k, self.t = k, float(times[k - first + (code != DO_STEP)])
            rows = self._rows_through(k - 1)
            recorded = min((rows - 1) * every, n_steps)  # the step of the last row
            recorder.advance(rows, float(times[max(recorded - first + 1, 0)]))
            if failed:
                return self._compiled_failure(plan, code, times[k - first:k - first + 2])
            if self._interrupt.requested:
                raise KeyboardInterrupt
            if (k - 1) % PROGRESS_EVERY == 0:
                self._progress(k - 1)
            first = k
        return []

    def stop(self) -> None:
        """fmi2/fmi3Terminate every instance (a run that reached its stop time)."""
        self.coupling.each("terminate")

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

    def _record(self, k: int, t: float, always: bool = False) -> None:
        """Record the row of point k at t if it is one (every `every`-th and
        the last): read what no transfer reads, hand the row over.

        Parameters
        ----------
        k : the point's step index
        t : its communication point, s
        always : record it whatever k is (the last point of a run that ended early)
        """
        if always or k % self.every == 0 or k == self.clock.n_steps:
            self.coupling.read_extra()
            self.recorder.record(-(-k // self.every), t, self.coupling.row)

    def _rows_through(self, k: int) -> int:
        """The rows recorded once point k is: every `every`-th point from t_0, and t_N."""
        last = k == self.clock.n_steps and k % self.every != 0
        return k // self.every + 1 + last

    def _do_steps(self) -> list:
        """(instance, its raw fmi2DoStep, its fmi2Component, its rate) of
        each component, in the order they step."""
        return [(inst, inst.stepper(), inst.fmu.component, c.rate)
                for c, inst in ((c, self.instances[c.name]) for c in self.components)]

    def _due_steps(self, do_step: list, k: int) -> list:
        """The doSteps of step k (from t_k-1): (instance, fmi2DoStep,
        component, step in s) of each component due, a component of rate n
        every n-th point over n h (the last over what is left to t_N).

        Parameters
        ----------
        do_step : `_do_steps()`
        k : the step index
        """
        h, left = self.clock.step, self.clock.n_steps - (k - 1)
        return [(inst, func, comp, min(n, left) * h) for inst, func, comp, n in do_step
                if (k - 1) % n == 0]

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
            inst = do_step[out.index][0]
            _stepped(inst, inst.step_result(out.status, out.terminate, out.early, out.reached),
                     t, ended)
            ended += _step(self._due_steps(do_step[out.index + 1:], self.k), t)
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
            coupling.at(self.k)
            self.algorithm.exchange(coupling, self.k)
            self._record(self.k, self.t, always=True)
        recorder.flush()
        self._terminate_quietly()
        who = ", ".join(inst.name for inst, _ in ended)
        flags = " or ".join(sorted({_ASKED[inst.prefix] for inst, _ in ended}))
        text = (f"{who} asked to stop at t = {reached:.9g} s ({flags}): the run ended "
                f"there, last row at t = {recorder.last_time(self.clock.start):.9g} s")
        warnings.warn(text, stacklevel=5)  # the caller of master.simulate
        return recorder.finish(f"ended: {text}", self.clock.start, stopped=False)

    def _terminate_quietly(self) -> None:
        """fmi2/fmi3Terminate every instance after a discard, whatever it returns."""
        for inst in self.instances.values():
            if inst.instantiated:
                inst.raw(f"{inst.prefix}Terminate")(inst.fmu.component)


_ASKED = {"fmi2": "fmi2Terminated", "fmi3": "terminateSimulation"}
"""How an FMU of each FMI version asks to stop."""


def _step(do_step: list, t: float) -> list:
    """fmi2DoStep of every FMU given from t.

    Parameters
    ----------
    do_step : (instance, its fmi2DoStep, its component, its step in s) of each FMU
    t : the step's start, s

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
    for inst, func, component, step in do_step:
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
        reached = inst.asked_to_stop(t) if status == Status.DISCARD else None
        if reached is None:
            raise FmuFailure(inst, f"{inst.prefix}DoStep", status)
        ended.append((inst, reached))


def _whole(value, name: str) -> int:
    """`value` if it is a whole number >= 1 (not a bool).

    Parameters
    ----------
    value : the value given
    name : what it is, for the message

    Raises
    ------
    CoSimulationError
        otherwise, naming `name`
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < 1:
        raise CoSimulationError(f"{name} must be a whole number >= 1, got {value!r}")
    return int(value)


def _with_rates(components: Sequence[Component], rates: dict) -> list:
    """The components with the rates of `rates` over their own.

    Parameters
    ----------
    components : the Component list
    rates : instance -> n

    Raises
    ------
    CoSimulationError
        for a rate of an unknown instance or one that is not a whole number >= 1
    """
    names = {c.name for c in components}
    unknown = sorted(set(rates) - names)
    if unknown:
        raise CoSimulationError(f"rate of unknown instance(s) {', '.join(unknown)} (instances: "
                                f"{', '.join(sorted(names))})")
    chosen = [replace(c, rate=rates[c.name]) if c.name in rates else c for c in components]
    for c in chosen:
        _whole(c.rate, f"the rate of {c.name}")
    return chosen


class _Reporting:
    """Hands a paced run's report to on_pacing once the run ends, however it ends.

    Parameters
    ----------
    pacer : the run's Pacer, or None (nothing to report)
    on_pacing : on_pacing(report), or None
    """

    def __init__(self, pacer, on_pacing):
        self.pacer, self.on_pacing = pacer, on_pacing

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.pacer is not None and self.on_pacing is not None:
            self.on_pacing(self.pacer.report())
        return False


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
