"""The native binary, called straight through ctypes: NULL pointers and
calls in the wrong mode return fmi2Error (with a logged reason where there
is an instance to log for), never crash."""
import ctypes
import math
import shutil
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

OK, ERROR = 0, 3
P, D, SZ, U = ctypes.c_void_p, ctypes.c_double, ctypes.c_size_t, ctypes.c_uint
LOGGER = ctypes.CFUNCTYPE(None, P, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", P), ("freeMemory", P),
                ("stepFinished", P), ("componentEnvironment", P)]


@pytest.fixture(scope="module")
def lib(models):
    fmu = models / "MGSTAControllerNative.fmu"
    md = read_model_description(str(fmu))
    unzipdir = Path(extract(str(fmu)))
    dll = ctypes.CDLL(str(unzipdir / "binaries" / "linux64" / "MGSTAControllerNative.so"))
    dll.fmi2Instantiate.restype = P
    dll.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p,
                                    P, ctypes.c_int, ctypes.c_int]
    signatures = {"fmi2DoStep": [P, D, D, ctypes.c_int], "fmi2GetReal": [P, P, SZ, P],
                  "fmi2SetReal": [P, P, SZ, P], "fmi2GetFMUstate": [P, P], "fmi2SetFMUstate": [P, P],
                  "fmi2FreeFMUstate": [P, P], "fmi2SerializedFMUstateSize": [P, P, P],
                  "fmi2DeSerializeFMUstate": [P, P, SZ, P], "fmi2GetInteger": [P, P, SZ, P],
                  "fmi2SetupExperiment": [P, ctypes.c_int, D, D, ctypes.c_int, D]}
    for name in ("fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
                 "fmi2Reset", "fmi2CancelStep"):
        signatures[name] = [P]
    for name, args in signatures.items():
        getattr(dll, name).argtypes = args
    dll.fmi2FreeInstance.argtypes = [P]
    yield dll, md.guid
    shutil.rmtree(unzipdir, ignore_errors=True)


class Instance:
    def __init__(self, lib, guid=None, kind=1):
        self.dll, default_guid = lib
        self.messages = []
        self.callbacks = Callbacks(logger=LOGGER(self._log))
        self.c = self.dll.fmi2Instantiate(b"native", kind, (guid or default_guid).encode(), b"",
                                          ctypes.addressof(self.callbacks), 0, 0)

    def _log(self, env, name, status, category, message):
        self.messages.append((status, message.decode()))

    def __getattr__(self, name):
        function = getattr(self.dll, f"fmi2{name}")
        return lambda *args: function(self.c, *args)

    def last(self):
        return self.messages[-1] if self.messages else None


def reals(*values):
    return (ctypes.c_double * len(values))(*values)


def refs(*vrs):
    return (ctypes.c_uint * len(vrs))(*vrs)


def test_null_component_everywhere(lib):
    dll, _ = lib
    assert dll.fmi2DoStep(None, 0.0, 1e-3, 1) == ERROR
    assert dll.fmi2GetReal(None, refs(0), 1, reals(0)) == ERROR
    assert dll.fmi2SetReal(None, refs(0), 1, reals(0)) == ERROR
    assert dll.fmi2EnterInitializationMode(None) == ERROR
    assert dll.fmi2GetFMUstate(None, ctypes.byref(P())) == ERROR
    dll.fmi2FreeInstance(None)


def test_instantiate_refuses_bad_arguments(lib):
    dll, guid = lib
    assert dll.fmi2Instantiate(b"x", 1, guid.encode(), b"", None, 0, 0) is None
    wrong_guid = Instance(lib, guid="{00000000-0000-0000-0000-000000000000}")
    assert wrong_guid.c is None and "GUID" in wrong_guid.last()[1]
    model_exchange = Instance(lib, kind=0)
    assert model_exchange.c is None and "co-simulation" in model_exchange.last()[1]


def test_calls_in_the_wrong_mode(lib):
    inst = Instance(lib)
    assert inst.DoStep(0.0, 1e-3, 1) == ERROR
    assert inst.last() == (ERROR, "fmi2DoStep is not allowed in mode Instantiated")
    assert inst.ExitInitializationMode() == ERROR
    assert inst.Terminate() == ERROR
    assert inst.EnterInitializationMode() == OK
    assert inst.SetupExperiment(0, 0.0, 0.0, 0, 0.0) == ERROR
    assert inst.DoStep(0.0, 1e-3, 1) == ERROR
    assert inst.ExitInitializationMode() == OK
    assert inst.EnterInitializationMode() == ERROR
    assert inst.SetReal(refs(25), 1, reals(40.0)) == ERROR       # k1 is fixed
    assert "fixed parameter" in inst.last()[1]
    assert inst.CancelStep() == ERROR
    assert inst.Terminate() == OK
    assert inst.DoStep(0.0, 1e-3, 1) == ERROR
    assert inst.Reset() == OK and inst.EnterInitializationMode() == OK
    inst.FreeInstance()


def test_null_and_out_of_range_arguments(lib):
    inst = Instance(lib)
    assert inst.EnterInitializationMode() == OK and inst.ExitInitializationMode() == OK
    value = reals(0.0)
    assert inst.GetReal(None, 1, value) == ERROR
    assert inst.GetReal(refs(0), 1, None) == ERROR
    assert inst.SetReal(refs(0), 1, None) == ERROR
    assert inst.GetReal(refs(50), 1, value) == ERROR
    assert "value reference 50" in inst.last()[1]
    assert inst.SetReal(refs(12), 1, reals(1.0)) == ERROR         # nu[1] is an output
    assert inst.GetInteger(refs(0), 1, (ctypes.c_int * 1)()) == ERROR
    assert inst.GetReal(None, 0, None) == OK                        # nothing asked
    for h in (0.0, -1e-3, math.nan, math.inf):
        assert inst.DoStep(0.0, h, 1) == ERROR
    assert inst.GetFMUstate(None) == ERROR
    assert inst.SetFMUstate(None) == ERROR
    assert inst.FreeFMUstate(None) == ERROR
    assert inst.SerializedFMUstateSize(None, ctypes.byref(SZ())) == ERROR
    assert inst.DeSerializeFMUstate(None, 8, ctypes.byref(P())) == ERROR
    assert inst.DoStep(0.0, 1e-3, 1) == OK                          # still usable
    inst.FreeInstance()
