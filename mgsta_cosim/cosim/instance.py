"""One FMI 2.0 or FMI 3.0 co-simulation FMU instance as the master uses it.

It holds the model description, the fmpy wrapper, the FMU's raw FMI
functions (called without fmpy's per-call Python wrapper; the master checks
the returned status itself) and the FMU's own log messages. What differs
for FMI 3.0 (its element variables, calls and doStep) is `instance3`'s.

`read_description` checks an FMU file before anything of it is unpacked or
loaded (a zip, not truncated, within MAX_UNPACKED_SIZE, no entry twice, every
entry intact, one valid FMI 2.0 or 3.0 co-simulation modelDescription.xml, a
modelIdentifier that is a plain C identifier, a binary for this platform:
binaries/linux64 for FMI 2.0, binaries/x86_64-linux for FMI 3.0) and says
in one line what is wrong.
What it read is kept by the file's SHA-256 (a file of the same content is
not checked and parsed again); `RunFmus` unpacks and loads each FMU file of
a run once, its instances sharing the loaded binary where FMI allows.
"""
from __future__ import annotations

import copy
import ctypes
import hashlib
import math
import os
import re
import shutil
import tempfile
import threading
import zipfile
import zlib
from collections import Counter
from pathlib import Path

from fmpy import extract, platform, platform_tuple, read_model_description, sharedLibraryExtension
from fmpy.model_description import ValidationError
from fmpy.fmi1 import calloc, free
from fmpy.fmi3 import FMU3Slave
from fmpy.fmi2 import (FMU2Slave, printLogMessage, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE,
                       fmi2Integer, fmi2LastSuccessfulTime, fmi2Real, fmi2String,
                       fmi2Terminated, fmi2ValueReference)

from .errors import CoSimulationError
from .options import MAX_UNPACKED_SIZE
from .instance3 import Fmi3Methods, flat_variables
from .status import FmuFailure, Status, failed, status_name

__all__ = ["FmuInstance", "Fmu3Instance", "FmuLibrary", "RunFmus", "LoadedFmu", "file_stamp",
           "FmuFailure", "TYPES", "SETTABLE", "MAX_UNPACKED_SIZE", "value_type", "shared_callbacks", "release",
           "read_description", "read_archive", "one_line", "flat_variables", "VERSIONS"]

_C_IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

TYPES = ("Real", "Integer", "Boolean")
"""Variable types the master connects and records."""
SETTABLE = ("parameter", "input")
"""Causalities whose value may be set before the run (start values)."""
VERSIONS = ("2.0", "3.0")
"""The FMI versions the master runs."""


def value_type(var) -> str:
    """The variable's type as connected and recorded (Enumeration = Integer).

    Parameters
    ----------
    var : an fmpy ScalarVariable or an FMI 3.0 instance3.Element

    Returns
    -------
    "Real", "Integer", "Boolean", "String" (or an FMI 3 type the master does not handle)
    """
    return "Integer" if var.type == "Enumeration" else var.type


CTYPES = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}
CONVERT = {"Real": float, "Integer": int, "Boolean": int}


def one_line(text: str) -> str:
    """`text` with its lines joined by "; " (messages are one line each)."""
    return "; ".join(line.strip(" -") for line in str(text).splitlines() if line.strip(" -"))


def _archive_problem(z: zipfile.ZipFile, limit: int) -> str | None:
    """Why the open FMU archive `z` is refused before reading its model
    description (None: it is not).

    Refused: duplicate entries, the declared uncompressed size above `limit`,
    no modelDescription.xml.

    Parameters
    ----------
    z : the open archive
    limit : the largest declared uncompressed size, bytes
    """
    names = z.namelist()
    twice = sorted(name for name, n in Counter(names).items() if n > 1)
    if twice:
        return f"the archive holds {twice[0]} more than once"
    size = sum(info.file_size for info in z.infolist())
    if size > limit:
        return f"it would unpack to {size} bytes, more than the limit of {limit} bytes"
    if "modelDescription.xml" not in names:
        return "no modelDescription.xml in the archive"
    return None


def _description_problem(md, names: list[str]) -> str | None:
    """Why the model description `md` of an FMU cannot be run (None: it can).

    Parameters
    ----------
    md : fmpy's ModelDescription
    names : the entry names of the FMU's archive
    """
    if md.fmiVersion not in VERSIONS:
        return (f"it is an FMI {md.fmiVersion} FMU, only FMI {' and '.join(VERSIONS)} "
                f"are supported")
    if md.coSimulation is None:
        return "it is a Model Exchange FMU, the master needs co-simulation"
    identifier = md.coSimulation.modelIdentifier or ""
    if not _C_IDENTIFIER.fullmatch(identifier):
        return f"modelIdentifier {identifier!r} is not a plain C identifier"
    here = platform if md.fmiVersion == "2.0" else platform_tuple
    binary = f"binaries/{here}/{identifier}{sharedLibraryExtension}"
    if binary not in names:
        others = sorted({n.split("/")[1] for n in names
                         if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[1]})
        return (f"no binary for {here} ({binary}); it has binaries for: "
                f"{', '.join(others) or 'none'}")
    return None


def read_description(fmu: Path | str, limit: int = MAX_UNPACKED_SIZE):
    """The model description of the FMU file `fmu`, checked so that the
    master can unpack and load it.

    See the module's docstring.

    Parameters
    ----------
    fmu : the FMU's path
    limit : the largest declared uncompressed size of its archive, bytes

    Returns
    -------
    fmpy's ModelDescription

    Raises
    ------
    CoSimulationError
        with one line saying what is wrong (without the file's name)
    """
    md, names = read_archive(fmu, limit)
    problem = _description_problem(md, names)
    if problem:
        raise CoSimulationError(problem)
    return md


READ_CACHE_SIZE = 64
"""How many files' model descriptions read_archive keeps (by content)."""
_READ: dict[tuple[str, int], tuple] = {}
"""(SHA-256 of an FMU file, limit) -> (ModelDescription, entry names) it read."""
_READ_LOCK = threading.Lock()
"""Guards _READ (a campaign's worker threads read FMUs at once)."""


def _digest(path: Path) -> str:
    """The SHA-256 of the file at `path` (hex)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def read_archive(fmu: Path | str, limit: int = MAX_UNPACKED_SIZE):
    """The model description of the FMU file `fmu` and its archive's entry names.

    Checked as an archive (a zip, not truncated or damaged, no entry twice,
    within `limit` bytes declared uncompressed, one valid modelDescription.xml)
    but not whether the master can run it here. A file of the same content
    (SHA-256) as one read before under the same `limit` gets what was read
    then (the same objects: not to be changed), without checking it again.

    Parameters
    ----------
    fmu : the FMU's path
    limit : in bytes

    Returns
    -------
    (fmpy's ModelDescription, the entry names)

    Raises
    ------
    CoSimulationError
        with one line (without the file's name)
    """
    path = Path(fmu)
    try:
        key = (_digest(path), limit)
    except OSError:  # not a file that can be read: said as before, nothing kept
        return _check_and_parse(path, limit)
    with _READ_LOCK:
        read = _READ.get(key)
    if read is None:
        read = _check_and_parse(path, limit)
        with _READ_LOCK:
            while len(_READ) >= READ_CACHE_SIZE:
                del _READ[next(iter(_READ))]
            _READ[key] = read
    return read


def _check_and_parse(path: Path, limit: int):
    """read_archive's checks and parse of the file at `path` (`limit` in bytes).

    Parameters
    ----------
    path : the FMU file
    limit : in bytes

    Returns
    -------
    (fmpy's ModelDescription, the entry names)

    Raises
    ------
    CoSimulationError
        with one line (without the file's name)
    """
    if not zipfile.is_zipfile(path):
        raise CoSimulationError("not a zip archive (or a truncated one)")
    try:
        with zipfile.ZipFile(path) as z:
            problem = _archive_problem(z, limit)
            broken = None if problem else z.testzip()
            names = z.namelist()
    except (zipfile.BadZipFile, zlib.error, OSError, EOFError, RuntimeError, ValueError) as exc:
        raise CoSimulationError(f"a damaged zip archive ({one_line(exc)})") from None
    if broken is not None:
        problem = f"a damaged zip archive (entry {broken} fails its check)"
    if problem:
        raise CoSimulationError(problem)
    try:
        md = read_model_description(str(path))
    except ValidationError as exc:
        more = f" (and {len(exc.problems) - 1} more)" if len(exc.problems) > 1 else ""
        raise CoSimulationError(f"invalid modelDescription.xml: {one_line(exc.problems[0])}{more}") from None
    except Exception as exc:  # fmpy raises bare exceptions (XML, versions, attributes)
        raise CoSimulationError(f"invalid modelDescription.xml: {one_line(exc)}") from None
    return md, names


_LOGGING: dict[str, "FmuInstance"] = {}
"""Instances whose log messages the master collects, by instance name."""


def _route(env, instance_name, status, category, message):
    """The FMI logger: a message of one of ours goes to its instance's log,
    any other to fmpy's printer.

    Parameters
    ----------
    env : the component environment, passed on
    instance_name : the instance's name, bytes
    status : the message's status
    category : its category, passed on
    message : its text, bytes
    """
    name = instance_name.decode("utf-8", "replace") if instance_name else ""
    inst = _LOGGING.get(name)
    if inst is None:  # not one of ours: what fmpy does by default
        printLogMessage(env, instance_name, status, category, message)
        return
    text = message.decode("utf-8", "replace") if message else ""
    inst.log.append((status_name(status), text))


_ROUTE = fmi2CallbackLoggerTYPE(_route)  # module-level: it must outlive every FMU


def shared_callbacks(instances: dict) -> fmi2CallbackFunctions:
    """FMI callbacks for the instances of a run.

    fmpy's native logger proxy (which formats the variadic message) keeps a
    single, process-wide Python target, so that target is one module-level
    function that routes the messages to the instances by instance name
    (`release` ends that).

    Parameters
    ----------
    instances : instance name -> FmuInstance

    Returns
    -------
    the fmi2CallbackFunctions to pass to fmi2Instantiate
    """
    _LOGGING.update(instances)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _ROUTE
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    try:
        from fmpy.logging import addLoggerProxy
        addLoggerProxy(ctypes.byref(callbacks))
    except ImportError:  # pragma: no cover - fmpy without its logging extension
        pass
    return callbacks


def release(instances: dict) -> None:
    """Stop collecting the log messages of `instances` (instance name -> FmuInstance)."""
    for name, inst in instances.items():
        if _LOGGING.get(name) is inst:
            del _LOGGING[name]


class LoadedFmu:
    """The FMU file `fmu` unpacked into a folder of its own and its binary loaded.

    Attributes
    ----------
    md : the model description
    variables : the model variables by name (FMI 3.0: the element variables,
        instance3.flat_variables)
    unzipdir : the folder it is unpacked into
    fmu : the fmpy wrapper (its `dll`)
    stamp : the file's (size, mtime) when it was read
    users : the instances of a run that use it (RunFmus), which unloads it
        when the last one is freed
    corrupted : one of its instances ended in fmi2Fatal: no function of its
        binary is called again (it stays loaded)

    Raises
    ------
    CoSimulationError
        (one line, see read_description) for a file the master cannot load;
        then nothing of it is left unpacked
    """

    def __init__(self, fmu: Path | str):
        self.path = Path(fmu)
        self.stamp = file_stamp(self.path)
        self.md = read_description(self.path)
        self.variables = {v.name: v for v in flat_variables(self.md)}
        self.in_use = False
        self.users, self.corrupted = 0, False
        self.unzipdir = tempfile.mkdtemp(prefix="mgsta_fmu_")
        step, cwd = "it cannot be unpacked", os.getcwd()
        try:
            extract(str(self.path), self.unzipdir)
            step = "its binary cannot be loaded"
            slave = FMU2Slave if self.md.fmiVersion == "2.0" else FMU3Slave
            self.fmu = slave(guid=self.md.guid, unzipDirectory=self.unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier,
                             instanceName=self.md.coSimulation.modelIdentifier)
        except Exception as exc:  # fmpy, zipfile and ctypes raise bare exceptions
            os.chdir(cwd)  # fmpy leaves the process in the binary's folder when loading fails
            shutil.rmtree(self.unzipdir, ignore_errors=True)
            reason = one_line(exc).replace(f"{self.unzipdir}/", "")
            raise CoSimulationError(f"{step} ({reason})") from None

    def close(self) -> None:
        """Unload the binary and remove the unpacked folder."""
        try:
            self.fmu.freeLibrary()
        finally:
            shutil.rmtree(self.unzipdir, ignore_errors=True)

    def leave(self) -> None:
        """One instance of a run no longer uses it: after the last, unload
        the binary (unless corrupted) and remove the unpacked folder."""
        self.users -= 1
        if self.users == 0:
            if self.corrupted:
                shutil.rmtree(self.unzipdir, ignore_errors=True)
            else:
                self.close()


def file_stamp(path: Path) -> tuple[int, int]:
    """(size in bytes, modification time in ns) of the file at `path`."""
    info = os.stat(path)
    return info.st_size, info.st_mtime_ns


class FmuLibrary:
    """FMUs kept unpacked and loaded across runs (pass it to `simulate` or
    `simulate_system` as `library`): each run gets a fresh instance
    (fmi2Instantiate, and fmi2FreeInstance at its end) from a copy loaded
    before; a file whose size or modification time changed is loaded
    again. Two components of one file in a run get two copies, as without
    a library. `close()` (or leaving a `with` block) unloads everything.
    """

    def __init__(self):
        self.copies: dict[Path, list[LoadedFmu]] = {}

    def instance(self, name: str, fmu: Path | str) -> "FmuInstance":
        """A new FmuInstance of the FMU file `fmu`, from a loaded copy not in
        use (loaded now if there is none).

        Parameters
        ----------
        name : the instance's name
        fmu : the FMU file

        Raises
        ------
        CoSimulationError
            for a file the master cannot load
        """
        key = Path(fmu).resolve()
        try:
            stamp = file_stamp(key)
        except OSError as exc:
            raise CoSimulationError(f"it cannot be read ({exc.strerror})") from None
        copies = self.copies.setdefault(key, [])
        for stale in [c for c in copies if c.stamp != stamp and not c.in_use]:
            copies.remove(stale)
            stale.close()
        loaded = next((c for c in copies if c.stamp == stamp and not c.in_use), None)
        if loaded is None:
            loaded = LoadedFmu(key)
            copies.append(loaded)
        loaded.in_use = True
        return instance_of(loaded)(name, fmu, loaded, self)

    def discard(self, loaded: LoadedFmu) -> None:
        """Forget the copy `loaded` (its instance ended in fmi2Fatal: it may
        not be freed, so its binary stays loaded) and remove its folder."""
        copies = self.copies.get(loaded.path, [])
        if loaded in copies:
            copies.remove(loaded)
        shutil.rmtree(loaded.unzipdir, ignore_errors=True)

    def close(self) -> None:
        """Unload every copy not in use and remove its folder."""
        for copies in self.copies.values():
            for loaded in [c for c in copies if not c.in_use]:
                copies.remove(loaded)
                loaded.close()

    def __enter__(self) -> "FmuLibrary":
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False


class RunFmus:
    """The FMUs of one run without a library: each FMU file unpacked and
    loaded once, its instances sharing the loaded binary (several
    fmi2Instantiate on one library, as FMI 2.0 allows unless the FMU says
    canBeInstantiatedOnlyOncePerProcess; such an FMU gets a copy for each
    instance). The last instance of a copy freed unloads it.
    """

    def __init__(self):
        self.loads: dict[Path, LoadedFmu] = {}

    def instance(self, name: str, fmu: Path | str) -> "FmuInstance":
        """A new FmuInstance of the FMU file `fmu`, from the copy its other
        instances of this run use (loaded now for the first).

        Parameters
        ----------
        name : the instance's name
        fmu : the FMU file

        Raises
        ------
        CoSimulationError
            for a file the master cannot load
        """
        key = Path(fmu).resolve()
        loaded = self.loads.get(key)
        if loaded is None:
            loaded = LoadedFmu(key)
            if not loaded.md.coSimulation.canBeInstantiatedOnlyOncePerProcess:
                self.loads[key] = loaded
        return instance_of(loaded)(name, fmu, loaded)


def instance_of(loaded: LoadedFmu) -> type:
    """The instance class of the loaded FMU `loaded`: FmuInstance (FMI 2.0) or Fmu3Instance."""
    return FmuInstance if loaded.md.fmiVersion == "2.0" else Fmu3Instance


class FmuInstance:
    """A loaded (not yet instantiated) FMI 2.0 FMU.

    Loaded for this instance alone, a copy `loaded` shared by the instances
    of a run (RunFmus), or the copy `loaded` of an FmuLibrary.

    Parameters
    ----------
    name : its name in the system
    fmu : the FMU file
    loaded : a copy of a RunFmus or of an FmuLibrary, or None: loaded for
        this instance alone
    library : the library of `loaded`, to hand the copy back (None: not a
        library's)

    Raises
    ------
    CoSimulationError
        (one line, see read_description) for a file the master cannot load;
        then nothing of it is left unpacked
    """

    prefix = "fmi2"
    """The FMI functions' prefix."""
    set_types = (*TYPES, "String")
    """The types of the variables whose start values `set_start` sets."""

    def __init__(self, name: str, fmu: Path | str, loaded: LoadedFmu | None = None,
                 library: FmuLibrary | None = None):
        self.name = name
        self.path = Path(fmu)
        self.own = library is None
        self.loaded = LoadedFmu(self.path) if loaded is None else loaded
        self.library = library
        self.left = not self.own  # whether it no longer counts as a user of its copy
        if self.own:
            self.loaded.users += 1
        self.md, self.variables = self.loaded.md, self.loaded.variables
        self.unzipdir = self.loaded.unzipdir
        self.fmu = copy.copy(self.loaded.fmu)  # the binary shared, its component its own
        self.log: list[tuple[str, str]] = []
        self._instantiated = False
        self.used = False

    @property
    def instantiated(self) -> bool:
        """Whether it is instantiated and may be called: no instance of its
        binary ended in fmi2Fatal. Set False without `free` (as the master
        does after fmi2Fatal), the binary is corrupted for every instance
        of it: none is called or freed again, and it stays loaded."""
        return self._instantiated and not self.loaded.corrupted

    @instantiated.setter
    def instantiated(self, value: bool) -> None:
        if self._instantiated and not value:
            self.loaded.corrupted = True
        self._instantiated = value

    def messages(self) -> str:
        """The FMU's last log messages, for error reports."""
        return "; ".join(f"[{s}] {m}" for s, m in self.log[-10:]) or "no log message"

    def raw(self, function: str):
        """The FMU's ctypes function `function` (argtypes set by fmpy)."""
        return getattr(self.fmu.dll, function)

    def call(self, function: str, *args) -> None:
        """Call FMI `function` on this instance with `args` after the
        component; raise FmuFailure on a bad status."""
        status = self.raw(function)(self.fmu.component, *args)
        if failed(status):
            raise FmuFailure(self, function, status)

    def of(self, *causalities: str) -> list:
        """The model variables whose causality is one of `causalities`."""
        return [v for v in self.variables.values() if v.causality in causalities]

    def feedthrough(self, output) -> list:
        """Inputs the output depends on directly (all inputs if undeclared); of
        an FMI 3.0 array element, every element of the arrays its array depends on."""
        array = getattr(output, "array", output)
        for unknown in self.md.outputs:
            if unknown.variable is array:
                if unknown.dependencies is not None:
                    return [v for v in self.of("input")
                            if any(getattr(v, "array", v) is d for d in unknown.dependencies)]
                break
        return self.of("input")

    def setup_experiment(self, start: float, stop: float) -> None:
        """fmi2SetupExperiment: no tolerance, from `start` to `stop` (s).

        Parameters
        ----------
        start : t_0, s
        stop : the stop time, s
        """
        self.call("fmi2SetupExperiment", 0, 0.0, start, 1, stop)

    def enter_initialization(self) -> None:
        """fmi2EnterInitializationMode."""
        self.call("fmi2EnterInitializationMode")

    def exit_initialization(self) -> None:
        """Leave initialization mode (fmi2/fmi3ExitInitializationMode)."""
        self.call(f"{self.prefix}ExitInitializationMode")

    def terminate(self) -> None:
        """fmi2/fmi3Terminate."""
        self.call(f"{self.prefix}Terminate")

    def stepper(self):
        """Its raw fmi2DoStep(component, t, h, noSetFMUStatePriorToCurrentPoint)."""
        return self.raw("fmi2DoStep")

    def step_result(self, status: int, terminate: bool, early: bool, reached: float) -> int:
        """What the compiled loop's doStep returned, as the master reads it: the
        status itself (an fmi2DoStep has no terminateSimulation, earlyReturn or
        lastSuccessfulTime; instance3.Fmi3Methods reads them).

        Parameters
        ----------
        status : the fmi2Status
        terminate : unused
        early : unused
        reached : unused, s
        """
        return status

    def asked_to_stop(self, t: float) -> float | None:
        """After a discarded doStep from t (s): the time the FMU reached if it asked
        to stop, else None.

        Asked to stop: fmi2GetBooleanStatus(fmi2Terminated) true; None if it did not
        or cannot say (the status query not implemented: not terminated). The time
        is fmi2LastSuccessfulTime, or t if the FMU cannot say.

        Parameters
        ----------
        t : the discarded step's start, s
        """
        flag = fmi2Boolean(0)
        status = self.raw("fmi2GetBooleanStatus")(self.fmu.component, fmi2Terminated,
                                                  ctypes.byref(flag))
        if status > Status.WARNING or not flag.value:
            return None
        reached = fmi2Real(t)
        status = self.raw("fmi2GetRealStatus")(self.fmu.component, fmi2LastSuccessfulTime,
                                               ctypes.byref(reached))
        return reached.value if status <= Status.WARNING and math.isfinite(reached.value) else t

    def instantiate(self, callbacks) -> None:
        """fmi2Instantiate as co-simulation with `callbacks` (shared_callbacks)."""
        fmu = self.fmu
        fmu.callbacks = callbacks
        fmu.component = self.raw("fmi2Instantiate")(
            self.name.encode(), 1, self.md.guid.encode(),
            Path(self.unzipdir, "resources").as_uri().encode(),
            ctypes.byref(callbacks), 0, 0)
        if not fmu.component:
            raise FmuFailure(self, "fmi2Instantiate", Status.ERROR)
        self._instantiated = self.used = True

    def set_start(self, name: str, value) -> None:
        """Set the start value of variable `name`, converted to its type
        (checked against it beforehand).

        Parameters
        ----------
        name : a parameter or input
        value : its start value
        """
        var = self.variables[name]
        vr = (fmi2ValueReference * 1)(var.valueReference)
        kind = value_type(var)
        if kind == "String":
            buf = (fmi2String * 1)(str(value).encode())
        else:
            buf = (CTYPES[kind] * 1)(CONVERT[kind](value))
        status = self.raw(f"fmi2Set{kind}")(self.fmu.component, vr, 1, buf)
        if failed(status):
            raise FmuFailure(self, f"set {name}", status)

    def free(self) -> None:
        """fmi2/fmi3FreeInstance (if instantiated); then, loaded for this run,
        leave the copy (the last instance of it unloads it and removes the
        unpacked folder), else hand the copy back to its library (which
        forgets a copy left after fmi2Fatal)."""
        try:
            if self.instantiated:
                self._instantiated = False
                self.raw(f"{self.prefix}FreeInstance")(self.fmu.component)
            elif self.used and not self.own:
                self.library.discard(self.loaded)
        finally:
            if not self.left:
                self.left = True
                self.loaded.leave()
            self.loaded.in_use = False


class Fmu3Instance(Fmi3Methods, FmuInstance):
    """A loaded (not yet instantiated) FMI 3.0 co-simulation FMU: an
    FmuInstance whose calls are FMI 3.0's (instance3.Fmi3Methods).

    Parameters
    ----------
    name : its name in the system
    fmu : the FMU file
    loaded : as FmuInstance's
    library : as FmuInstance's
    """
