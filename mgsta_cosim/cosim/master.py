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
- checks every value on a connection for NaN/infinity (`check_finite`);
- checks every fmi2 status: fmi2Error/fmi2Fatal raise CoSimulationError
  naming instance, FMI function, time and the FMU's own log, with the rows
  completed so far in `.result`; fmi2Discard stops cleanly (every FMU
  terminated) and raises StoppedEarly, also with the rows completed; Ctrl-C
  stops after the current step (Interrupted, with the rows completed);
- streams the rows to `output_file` (CSV) as it goes (`recorder`), closing
  it with a `# stopped ...` line if the run stopped early.

It returns a NumPy structured array with a `time` field and one field per
recorded variable, `instance.variable`: by default every input and output.
"""
from __future__ import annotations

import itertools
import signal
import threading
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .algorithms import ALGORITHMS, algorithm_named
from .coupling import Coupling
from .errors import CoSimulationError, Interrupted, StoppedEarly
from .exchange import NonFiniteValue
from .inputs import InputTable
from .instance import FmuFailure, FmuInstance, release, shared_callbacks
from .model import Component, Connection
from .recorder import Recorder
from .status import Status, status_name
from .validate import check_system, step_count

__all__ = ["simulate", "CLOCKS"]

CLOCKS = ("exact", "summed")
"""exact: t_k = t0 + k h; summed: t_k = t_k-1 + h (ecos)."""


def simulate(components: Sequence[Component], connections: Sequence[Connection],
             stop_time: float, step: float = 1e-3, start_time: float = 0.0, *,
             algorithm="gauss-seidel", inputs: InputTable | None = None,
             record: Sequence[str] | None = None, output_file: Path | str | None = None,
             check_finite: bool = True, progress: Callable[[int], None] | None = None,
             clock: str = "exact", problems: Sequence[str] = ()) -> np.ndarray:
    """Co-simulate `components` coupled by `connections` with a fixed step.

    Parameters: components, Component list (their start_values are set
    before initialization); connections, Connection list; stop_time,
    start_time and step in s; algorithm, "gauss-seidel", "jacobi" or an
    algorithm object (see `algorithms`); inputs, an InputTable driving
    unconnected inputs; record, the names recorded (default: every input
    and output); output_file, a CSV file the rows stream to; check_finite,
    stop on NaN/inf on a Real connection; progress(k), called now and then
    with the number of steps done; clock, "exact" or "summed"; problems,
    lines found reading a system file, reported with the checks.
    Returns: a structured array, `time` and one field per recorded name,
    rows t_0 ... t_N. Raises CoSimulationError (StoppedEarly, Interrupted)
    with the completed rows in `.result`.
    """
    chosen = algorithm_named(algorithm)
    if chosen is None:
        raise CoSimulationError(f"unknown algorithm '{algorithm}' (choose from {', '.join(ALGORITHMS)})")
    if clock not in CLOCKS:
        raise CoSimulationError(f"unknown clock '{clock}' (choose from {', '.join(CLOCKS)})")
    n_steps = step_count(start_time, stop_time, step)
    instances: dict[str, FmuInstance] = {}
    try:
        check_system(components, connections, instances, inputs, record, problems)
        if clock == "exact":
            times = start_time + np.arange(n_steps + 1) * step
        else:
            times = np.array(list(itertools.accumulate([float(start_time)] + [step] * n_steps)))
        coupling = Coupling(instances, components, list(connections), chosen, inputs,
                            list(record) if record is not None else None, check_finite, times)
        recorder = Recorder(times, coupling.columns, coupling.record_slots, output_file)
        return _execute(coupling, chosen, recorder, start_time, stop_time, step, n_steps,
                        progress)
    finally:
        for inst in instances.values():
            inst.free()
        release(instances)


def _execute(coupling: Coupling, algorithm, recorder: Recorder, start_time, stop_time, step,
             n_steps, progress) -> np.ndarray:
    """Instantiate, initialize, step to the stop time; every failure ends in
    one of the master's exceptions carrying the rows recorded."""
    now = start_time

    def record(k: int) -> None:
        coupling.read_extra()
        recorder.record(k, coupling.row)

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
            record(0)
            do_step = [(inst, inst.raw("fmi2DoStep"), inst.fmu.component)
                       for inst in (coupling.instances[c.name] for c in components)]
            times, worst_ok = coupling.times, Status.WARNING
            for k in range(1, n_steps + 1):
                now = times[k - 1]
                for inst, func, component in do_step:
                    status = func(component, now, step, 1)
                    if status > worst_ok:
                        raise FmuFailure(inst, "fmi2DoStep", status)
                now = times[k]
                algorithm.exchange(coupling, k)
                record(k)
                if interrupt.requested:
                    raise KeyboardInterrupt
                if progress is not None and k % 250 == 0:
                    progress(k)
            if progress is not None:
                progress(n_steps)
            coupling.each("fmi2Terminate")
    except FmuFailure as exc:
        inst = exc.instance
        message = (f"{inst.name}: {exc.function} at t = {now:.6g} s returned "
                   f"{status_name(exc.status)}. FMU log: {inst.messages()}")
        if exc.status == Status.DISCARD:
            _terminate_quietly(coupling)
            raise StoppedEarly(f"stopped early: {message}", result=recorder.finish(message, start_time),
                               time=now) from None
        if exc.status >= Status.FATAL:
            inst.instantiated = False  # after fmi2Fatal the instance must not be freed
        raise CoSimulationError(message, result=recorder.finish(message, start_time),
                                time=now) from None
    except NonFiniteValue as exc:
        message = f"{exc} at t = {now:.6g} s"
        raise CoSimulationError(message, result=recorder.finish(message, start_time),
                                time=now) from None
    except KeyboardInterrupt:
        message = f"interrupted at t = {now:.6g} s"
        raise Interrupted(message, result=recorder.finish("interrupted", start_time),
                          time=now) from None
    except BaseException:
        recorder.finish("the master failed", start_time)
        raise
    return recorder.finish(None, start_time)


def _terminate_quietly(coupling: Coupling) -> None:
    """fmi2Terminate every instance after a discard, whatever it returns."""
    for inst in coupling.instances.values():
        if inst.instantiated:
            inst.raw("fmi2Terminate")(inst.fmu.component)


class _Interrupt:
    """While active (main thread only), Ctrl-C asks the run to stop after
    the current step instead of raising inside an FMU; a second Ctrl-C
    raises at once."""

    def __init__(self):
        self.requested = False
        self.previous = None

    def _handler(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc):
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)
        return False
