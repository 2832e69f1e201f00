"""A fixed-step co-simulation master for FMI 2.0 and 3.0 co-simulation FMUs.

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
(with an output file, the file read back). The run itself is an
`execution.Execution`; its settings, one `options.RunOptions` record.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .clock import CLOCKS
from .execution import PROGRESS_EVERY, Execution
from .model import Component, Connection
from .options import SYSTEM_FIELDS, RunOptions, run_options

__all__ = ["simulate", "CLOCKS", "PROGRESS_EVERY"]


def simulate(components: Sequence[Component], connections: Sequence[Connection],
             stop_time: float | None = None, step: float | None = None,
             start_time: float | None = None, *, options: RunOptions | None = None,
             problems: Sequence[str] = (), **settings) -> np.ndarray:
    """Co-simulate `components` coupled by `connections` with a fixed step.

    Parameters
    ----------
    components : Component list (their start_values are set before initialization)
    connections : Connection list
    stop_time, step, start_time : t_N, h and t_0 in s (None: those of
        `options`; its defaults: h = 1e-3 s, t_0 = 0)
    options : a RunOptions, the run's settings (None: the defaults)
    problems : lines found reading a system file, reported with the checks
    settings : RunOptions fields by keyword, over `options` (algorithm,
        inputs, record, output_file, check_finite, progress(k, n), clock,
        loop, library, on_complete; see RunOptions); a System's fields
        (parameter_set, start_values, max_unpacked_size) are refused:
        they are `simulate_system`'s

    Returns
    -------
    a structured array, `time` and one field per recorded name, rows t_0 ...
    t_N (fewer if an FMU asked to stop); with an output_file, the rows read
    back from it (see `recorder`)

    Raises
    ------
    CoSimulationError
        (StoppedEarly, Interrupted) with the completed rows in `.result`; a
        table too large for memory without an output file is refused up front
    """
    system_only = sorted(set(SYSTEM_FIELDS) & set(settings))
    if system_only:
        raise TypeError(f"simulate: {', '.join(system_only)}: options of a System, "
                        f"for simulate_system")
    chosen = run_options(options, {"stop_time": stop_time, "step": step,
                                   "start_time": start_time}, settings)
    return Execution(components, connections, chosen, problems).run()
