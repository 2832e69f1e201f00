"""Executing the runs of a campaign: on local processes or on Dask.

A task is a `Job` (run id, seed, start values); the closed loop travels as
the bytes of an SSP archive (FMUs inside), written into a temporary folder
of each worker once (keyed by its hash) and opened there once, with one
`FmuLibrary` per worker thread, so that each run is just instantiate + run.
No shared file system is needed. `execute_run` returns a `RunResult`: the
metrics, the status (the run's verdict, study.verdict.STATUSES: "converged",
"not converged", "diverged"; "failed"; or "interrupted": the run was
stopped by a signal and is no result) and ||s||(t) decimated. A Job of a
campaign over any SSP system carries its metrics (name -> expression): it
records the columns they read, its status is COMPLETED or "failed", and it
has no ||s||.
"""
from __future__ import annotations

import atexit
import concurrent.futures as futures
import functools
import hashlib
import logging
import math
import multiprocessing.util
import os
import shutil
import signal
import tempfile
import threading
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..cosim import CoSimulationError, FmuLibrary, Interrupted, read_ssp, simulate_system
from ..study import metrics
from ..study.verdict import CONVERGED, event_ends, plant_events
from .expressions import parse_metric
from .spec import METRICS

__all__ = ["ENVELOPE_STEP", "CONNECT_TIMEOUT", "RECORD", "COMPLETED", "Job", "RunResult", "Closed", "execute_run", "local_runs",
           "dask_runs", "default_workers"]

ENVELOPE_STEP = 0.01
"""Spacing (s) of the ||s||(t) samples a run returns for the envelope."""
CONNECT_TIMEOUT = "10s"
"""How long `dask_runs` tries to reach a scheduler at an address."""
RECORD = ([f"controller.s[{i}]" for i in range(1, 4)] + [f"controller.nu[{j}]" for j in range(1, 5)]
          + [f"robot.q[{i}]" for i in range(1, 4)] + [f"reference.qd[{i}]" for i in range(1, 4)])
"""The columns a run records: those the metrics need."""
COMPLETED = "completed"
"""The status of a run of a campaign over a system that ran to the end."""


@dataclass(frozen=True)
class Job:
    """One run.

    Parameters
    ----------
    run_id : the run's id (-1: the nominal run)
    values : "instance.variable" -> start value
    scenario : the parameter set (a system's variant; None: its first)
    stop_time, step : s (stop_time None: the system's DefaultExperiment)
    metrics : ((name, expression), ...), the metrics of a campaign over a
        system (expressions.parse_metric); None: the closed loop's
    algorithm : the master algorithm
    events : the run's timed events, a cosim.events.Events (None: none)
    """

    run_id: int
    values: dict
    scenario: str | None
    stop_time: float | None
    step: float
    metrics: tuple | None = None
    algorithm: str = "gauss-seidel"
    events: object = None


@dataclass
class RunResult:
    """The result of a Job.

    Parameters
    ----------
    run_id : the Job's
    status : its verdict (study.verdict.STATUSES), "failed" or "interrupted"
    message : why, in one line ("" if it converged)
    metrics : METRICS key -> value; nan where the run gave none
    s_norm : ||s|| every ENVELOPE_STEP s, empty if the run failed
    """

    run_id: int
    status: str
    message: str = ""
    metrics: dict = field(default_factory=lambda: dict.fromkeys(METRICS, math.nan))
    s_norm: np.ndarray = field(default_factory=lambda: np.zeros(0))


@dataclass
class Closed:
    """The closed loop shipped to the workers.

    Parameters
    ----------
    ssp : the bytes of its SSP archive
    digest : their SHA-256 (hex)
    """

    ssp: bytes
    digest: str = ""

    def __post_init__(self):
        self.digest = self.digest or hashlib.sha256(self.ssp).hexdigest()


_WORKER = threading.local()
_OPENED: list = []
"""Every (folder, System, FmuLibrary) this process opened, for `_clean_up`."""


def _system(closed: Closed):
    """The System of `closed` in this worker thread, with its FmuLibrary:
    the archive written into a temporary folder and opened the first time
    (per thread and digest), reused after; all removed when the process
    ends (`_clean_up`)."""
    cached = getattr(_WORKER, "systems", None)
    if cached is None:
        cached = _WORKER.systems = {}
    if closed.digest not in cached:
        if not _OPENED:
            atexit.register(_clean_up)  # a process of its own (dask-worker)
            multiprocessing.util.Finalize(None, _clean_up, exitpriority=10)  # a pool's process
        folder = Path(tempfile.mkdtemp(prefix=f"mgsta-campaign-{closed.digest[:12]}-"))
        path = folder / "closed_loop.ssp"
        path.write_bytes(closed.ssp)
        cached[closed.digest] = (read_ssp(path), FmuLibrary())
        _OPENED.append((folder, *cached[closed.digest]))
    return cached[closed.digest]


def _clean_up() -> None:
    """Unload the FMUs this process opened and remove their folders."""
    while _OPENED:
        folder, system, library = _OPENED.pop()
        library.close()
        if system.unpacked is not None:
            system.unpacked.cleanup()
        shutil.rmtree(folder, ignore_errors=True)


def execute_run(closed: Closed, job: Job) -> RunResult:
    """Run a Job and compute its verdict, metrics and ||s||(t).

    Parameters
    ----------
    closed : the closed loop
    job : the run, in memory, recording RECORD only

    Returns
    -------
    a RunResult: its verdict (study.metrics.run_verdict) and message, the
    metrics (study.metrics.summary, the floor after the plant's events and
    the timed events)
    and ||s|| every ENVELOPE_STEP s; a run that fails (an FMU error, a
    bad value) is one with status "failed" and a one-line message, never
    an exception
    """
    try:
        system, library = _system(closed)
        if job.metrics is not None:
            return _system_run(system, library, job)
        data = simulate_system(system, job.stop_time, job.step, parameter_set=job.scenario,
                               start_values=job.values, record=RECORD, library=library,
                               events=job.events)
    except Interrupted as exc:
        return RunResult(job.run_id, "interrupted", str(exc))
    except (CoSimulationError, ValueError, TypeError, OverflowError) as exc:
        return RunResult(job.run_id, "failed", " ".join(str(exc).split()) or type(exc).__name__)
    events = plant_events({**system.parameter_sets.get(job.scenario, {}), **job.values}) \
        + event_ends(job.events)
    with np.errstate(all="ignore"):  # a diverged run overflows: its row says so
        s = metrics.sliding_norm(data)  # once: the summary, the envelope and the verdict read it
        values = metrics.summary(data, 0.0, events, s)
        every = max(1, round(ENVELOPE_STEP / job.step))
        s_norm = s[::every]
        judged = metrics.run_verdict(data, s)
    found = {key: values[name] for key, name in METRICS.items()}
    message = "" if judged.status == CONVERGED else judged.reason
    return RunResult(job.run_id, judged.status, message, found, s_norm)


_parsed = functools.lru_cache(maxsize=None)(parse_metric)
"""parse_metric, once per expression and process."""


def _system_run(system, library, job: Job) -> RunResult:
    """Run a Job of a campaign over a system and evaluate its metrics.

    Parameters
    ----------
    system : the System
    library : its FmuLibrary
    job : the run, recording the columns its metrics read

    Returns
    -------
    a RunResult with status COMPLETED, the metrics, and as its message the
    warnings of the run (e.g. an FMU that asked to stop: the metrics are
    those of the rows up to there), "" if none

    Raises
    ------
    CoSimulationError
        if the run fails
    """
    expressions = {name: _parsed(text) for name, text in job.metrics}
    record = list(dict.fromkeys(c for e in expressions.values() for c in e.names))
    with warnings.catch_warnings(record=True) as caught:  # e.g. an FMU that asked to stop
        warnings.simplefilter("always")
        data = simulate_system(system, job.stop_time, job.step, parameter_set=job.scenario,
                               start_values=job.values, record=record or None,
                               algorithm=job.algorithm, library=library, events=job.events)
    found = {name: e.value(data) for name, e in expressions.items()}
    message = "; ".join(dict.fromkeys(" ".join(str(w.message).split()) for w in caught))
    return RunResult(job.run_id, COMPLETED, message, found)


def local_runs(closed: Closed, jobs: list[Job], workers: int):
    """Run jobs on local processes (ProcessPoolExecutor). Closing the
    generator (e.g. on Ctrl-C) cancels the runs not started.

    Parameters
    ----------
    closed : the closed loop, a Closed
    jobs : the runs
    workers : the number of local processes

    Yields
    ------
    each RunResult as it finishes (in no set order)
    """
    pool = futures.ProcessPoolExecutor(max_workers=workers, initializer=_worker_start,
                                       initargs=(os.getpid(), closed))
    try:
        pending = [pool.submit(_execute_shipped, job) for job in jobs]
        for done in futures.as_completed(pending):
            yield done.result()
    finally:
        try:
            pool.shutdown(wait=True, cancel_futures=True)
        except KeyboardInterrupt:  # a second Ctrl-C: stop the runs now
            _kill_workers(pool)
            raise


def _kill_workers(pool: futures.ProcessPoolExecutor) -> None:
    """Kill the worker processes of `pool` and let it go."""
    for process in list((pool._processes or {}).values()):  # no public way before Python 3.14
        process.kill()
    pool.shutdown(wait=False, cancel_futures=True)


WATCH_PERIOD = 0.2
"""How often (s) a worker process checks that the campaign still runs."""


_SHIPPED: list = []
"""The Closed a local worker process runs (given once, at its start)."""


def _execute_shipped(job: Job) -> RunResult:
    """execute_run of `job` on the closed loop this worker was started with
    (the SSP's bytes travel once per worker, not with every run).

    Parameters
    ----------
    job : the run
    """
    return execute_run(_SHIPPED[0], job)


def helper_pool() -> futures.ProcessPoolExecutor:
    """One local process started as a campaign's workers are (Ctrl-C left
    to this process, ended when this process is gone): for work beside
    this process' own, e.g. the worst run's re-run while the figures are
    drawn."""
    return futures.ProcessPoolExecutor(max_workers=1, initializer=_worker_start,
                                       initargs=(os.getpid(),))


def _worker_start(parent: int, closed: Closed | None = None) -> None:
    """In a worker process of the campaign process `parent`: Ctrl-C on the
    terminal reaches the whole group, the parent handles it (a run in
    progress stops as Interrupted); and a watchdog thread ends the worker
    once the campaign is gone (even killed with SIGKILL).

    Parameters
    ----------
    parent : the campaign's process id
    closed : the closed loop its runs run on (None: none, `helper_pool`)
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if closed is not None:
        _SHIPPED[:] = [closed]
    threading.Thread(target=_watch, args=(parent,), daemon=True, name="campaign-watchdog").start()


def _watch(parent: int) -> None:
    """End this process as soon as its parent is no longer `parent`."""
    while os.getppid() == parent:
        time.sleep(WATCH_PERIOD)
    os._exit(1)


DASK_CHUNK = 16
"""The most runs of one Dask task: a task costs the scheduler a few ms,
a run about 10 ms (benchmarks/bench_campaign.py)."""


def chunked(jobs: list[Job], workers: int) -> list[list[Job]]:
    """`jobs` in order, in chunks of at most DASK_CHUNK, at least four
    chunks a worker where there are runs enough (so that the workers end
    together).

    Parameters
    ----------
    jobs : the runs
    workers : the workers that share them
    """
    size = max(1, min(DASK_CHUNK, len(jobs) // (4 * max(1, workers))))
    return [jobs[i:i + size] for i in range(0, len(jobs), size)]


def execute_runs(closed: Closed, jobs: list[Job]) -> list[RunResult]:
    """execute_run of each of `jobs`, in order (a Dask task).

    Parameters
    ----------
    closed : the closed loop
    jobs : the runs
    """
    return [execute_run(closed, job) for job in jobs]


def dask_runs(closed: Closed, jobs: list[Job], scheduler: str, workers: int):
    """Run jobs on Dask, in tasks of a few runs each (`chunked`). The SSP's
    bytes are scattered to every worker once.

    Parameters
    ----------
    closed : the closed loop, a Closed
    jobs : the runs
    scheduler : "local-dask" starts a LocalCluster of `workers`
        single-threaded worker processes, else it is the address of an
        existing scheduler (tcp://host:port)
    workers : the worker processes of a "local-dask" cluster (elsewhere:
        the workers the runs are chunked for)

    Yields
    ------
    each RunResult as it finishes

    Raises
    ------
    CoSimulationError
        (one line) if the scheduler cannot be reached
    """
    import dask  # imported here: Dask takes a second to import, the other commands need none
    from distributed import Client, LocalCluster, as_completed

    with tempfile.TemporaryDirectory(prefix="mgsta-campaign-dask-") as scratch, \
            dask.config.set({"temporary-directory": scratch}):
        cluster = None
        try:
            if scheduler == "local-dask":
                cluster = _local_cluster(LocalCluster, workers, scratch)
                client = Client(cluster)
            else:
                client = _connect(Client, scheduler)
        except (OSError, TimeoutError, ValueError) as exc:
            if cluster is not None:
                cluster.close()
            raise CoSimulationError(f"cannot reach the Dask scheduler {scheduler}: "
                                    f"{' '.join(str(exc).split())}") from None
        try:
            shipped = client.scatter(closed, broadcast=True)
            pending = [client.submit(execute_runs, shipped, chunk, pure=False)
                       for chunk in chunked(jobs, workers)]
            for done in as_completed(pending):
                yield from done.result()
        except BaseException:   # Ctrl-C, SIGTERM, a closed generator: the cluster goes quietly
            _quiet_distributed()
            raise
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


def _quiet_distributed() -> None:
    """Silence distributed's loggers in this process below CRITICAL: a
    campaign stopped part-way closes its client and cluster mid-operation
    (a scatter, a gather), which the scheduler (in this process for
    "local-dask") would log as a traceback on stderr; so would asyncio, for
    a comm task of the scheduler's that the close left failed ("Task
    exception was never retrieved", seen on a loaded machine)."""
    for name in ("distributed", "tornado", "asyncio"):
        logging.getLogger(name).setLevel(logging.CRITICAL)


def _local_cluster(cluster_class, workers: int, scratch: str):
    """A cluster of single-threaded worker processes, started with SIGINT
    ignored, which they inherit: Ctrl-C is the campaign's (it closes the
    cluster), not a traceback from every worker.

    Parameters
    ----------
    cluster_class : distributed.LocalCluster
    workers : the number of worker processes
    scratch : the workers' local directory
    """
    in_main = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
    try:
        return cluster_class(n_workers=workers, threads_per_worker=1, processes=True,
                             dashboard_address=None, local_directory=scratch)
    finally:
        if in_main:
            signal.signal(signal.SIGINT, previous)


def _connect(client_class, address: str):
    """A client of the scheduler at `address` within CONNECT_TIMEOUT, the
    handshake included (a peer that never answers would hold Client
    forever): the attempt runs in a thread of its own, left behind if it
    does not finish.

    Parameters
    ----------
    client_class : distributed.Client
    address : the scheduler's address

    Raises
    ------
    TimeoutError
        if the attempt does not finish in time
    OSError
        for whatever the attempt raised (a peer sending garbage, a tls://
        address without a TLS configuration)
    """
    from dask.utils import parse_timedelta

    found = {}

    def attempt():
        try:
            found["client"] = client_class(address, timeout=CONNECT_TIMEOUT)
        except Exception as exc:  # noqa: BLE001 - any failure here means: not reached
            found["error"] = exc

    thread = threading.Thread(target=attempt, daemon=True, name="dask-connect")
    thread.start()
    thread.join(parse_timedelta(CONNECT_TIMEOUT) + 1.0)
    if "client" in found:
        return found["client"]
    if "error" in found:
        raise OSError(f"{type(found['error']).__name__}: {found['error']}")
    raise TimeoutError(f"no answer within {CONNECT_TIMEOUT}")


def default_workers() -> int:
    """The number of cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
