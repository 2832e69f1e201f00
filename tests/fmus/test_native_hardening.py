"""The native controller refuses FMU states it could not have produced
(issue 9, item 19) and applies a set call whole or not at all (item 20).

A serialized state is the ModelState of fmi2_core.h byte for byte: magic
(8 bytes), mode and outputs_valid (int32 each), start_time and time, then
values[vr] at each value reference and extra[N_EXTRA] (doubles). The tests
craft hostile states from a good one; every refused restore must leave
the instance exactly as it was and usable (step, Reset, FreeFMUstate).
The same checks on Integer variables and on a model's extra state are
tried on Counter (core_model/), a test model on the same core."""
import ctypes
import math
import struct

import numpy as np
import pytest

import core_model
from hosts.fmu_driver import INPUTS, OUTPUTS, Driven

H = 1e-3
FMU = "MGSTAControllerNative.fmu"
X = [0.1, -0.2, 0.3, 0.05, 0.0, -0.1, 0.0, 0.0, 0.7, 0.5, 0.5, 0.0]   # q, dq, qd, dqd
MODE, OUTPUTS_VALID, START_TIME, TIME, VALUES = 8, 12, 16, 24, 32      # byte offsets
N_EXTRA = 16                                                           # model_config.h
LEGAL_MODES = {"Instantiated": 1, "InitializationMode": 2, "StepComplete": 4, "Terminated": 8}
PARAMETERS = ["k1", "k2", "alpha", "beta", "b", "p", "Theta[1]", "Theta[2]", "Theta[3]",
              "Mn[1]", "Mn[2]", "Mn[3]", "kan", "ran", "ren", "L", "r", "v0[1]", "v0[2]", "v0[3]", "h"]
EVERYTHING = INPUTS + PARAMETERS + OUTPUTS


def _warm(models, **parameters):
    """An instance in step mode after 5 steps, v moved off v0."""
    inst = Driven(models / FMU).initialize(**{"v0[1]": 0.25, **parameters})
    inst.set(INPUTS, X)
    for k in range(5):
        inst.step(k, H)
    return inst


def _good_state(inst):
    """The serialized current state of `inst`."""
    state = inst.slave.getFMUstate()
    blob = inst.slave.serializeFMUstate(state)
    inst.slave.freeFMUstate(state)
    return blob


def _value_offset(inst, name):
    return VALUES + 8 * inst.vr[name]


def _extra_offset(inst):
    return VALUES + 8 * len(inst.vr)


def _patched(blob, offset, fmt, value):
    data = bytearray(blob)
    struct.pack_into(fmt, data, offset, value)
    return bytes(data)


# name -> (offset of the patched field given the instance, struct format, value, reason logged)
HOSTILE = {
    "mode 0": (lambda i: MODE, "<I", 0, "mode 0 is not"),
    "mode 0xffffffff": (lambda i: MODE, "<I", 0xFFFFFFFF, "mode 4294967295 is not"),
    "mode 3 (two modes at once)": (lambda i: MODE, "<I", 3, "mode 3 is not"),
    "mode 16": (lambda i: MODE, "<I", 16, "mode 16 is not"),
    "k1 NaN": (lambda i: _value_offset(i, "k1"), "<d", math.nan, "k1 = nan is not finite"),
    "b inf": (lambda i: _value_offset(i, "b"), "<d", math.inf, "b = inf is not finite"),
    "p = 0.7": (lambda i: _value_offset(i, "p"), "<d", 0.7, "must lie in (0, 0.5]"),
    "k1 = -1": (lambda i: _value_offset(i, "k1"), "<d", -1.0, "k1 = -1 must be > 0"),
    "Theta[2] = 0": (lambda i: _value_offset(i, "Theta[2]"), "<d", 0.0, "Theta[2] = 0 must be > 0"),
    "v0[1] NaN": (lambda i: _value_offset(i, "v0[1]"), "<d", math.nan, "v0[1] = nan is not finite"),
    "input q[1] NaN": (lambda i: _value_offset(i, "q[1]"), "<d", math.nan,
                       "input q[1] = nan is not finite"),
    "input dqd[3] -inf": (lambda i: _value_offset(i, "dqd[3]"), "<d", -math.inf,
                          "input dqd[3] = -inf is not finite"),
    "state v[2] NaN": (lambda i: _value_offset(i, "v[2]"), "<d", math.nan,
                       "integrator state v[2] is not finite"),
    "extra state NaN": (lambda i: _extra_offset(i), "<d", math.nan, "extra[0] = nan is not finite"),
    "prediction p[2] inf": (lambda i: _extra_offset(i) + 8, "<d", math.inf,
                            "extra[1] = inf is not finite"),
    "prediction flag 0.5": (lambda i: _extra_offset(i) + 24, "<d", 0.5,
                            "prediction flag extra[3] must be 0 or 1"),
    "sampling phase 1 of N = 1": (lambda i: _extra_offset(i) + 32, "<d", 1.0,
                                  "sampling phase extra[4] must be a whole number in "
                                  "[0, sample_steps - 1]"),
    "sampling phase 0.5": (lambda i: _extra_offset(i) + 32, "<d", 0.5,
                           "sampling phase extra[4] must be a whole number"),
    "sample_steps 0": (lambda i: _value_offset(i, "sample_steps"), "<d", 0.0,
                       "sample_steps = 0 must lie in [1, 1000000]"),
    "structure 3": (lambda i: _value_offset(i, "structure"), "<d", 3.0,
                    "structure = 3 must be one of 1 (paper), 2 (G0-normalised)"),
    "discretization 4": (lambda i: _value_offset(i, "discretization"), "<d", 4.0,
                         "discretization = 4 must be one of"),
    "h = 0": (lambda i: _value_offset(i, "h"), "<d", 0.0, "h = 0 must be > 0"),
    "time NaN": (lambda i: TIME, "<d", math.nan, "time nan is not finite"),
    "start time inf": (lambda i: START_TIME, "<d", math.inf, "start time inf is not finite"),
}


NOT_A_STATE = "not a serialized state of this model"
MALFORMED = {  # name -> the bytes made of a good state's bytes
    "8 bytes short": lambda blob: blob[:-8],
    "8 bytes long": lambda blob: blob + bytes(8),
    "empty": lambda blob: b"",
    "wrong magic": lambda blob: b"MGSTA1\0\0" + blob[8:],
    "all zeros": lambda blob: bytes(len(blob)),
}


def _hostile(inst, blob, name):
    """(bytes, reason the FMU must log) of hostile case `name` made from
    `blob`, a good serialized state of `inst`."""
    if name in MALFORMED:
        return MALFORMED[name](blob), NOT_A_STATE
    where, fmt, value, reason = HOSTILE[name]
    return _patched(blob, where(inst), fmt, value), reason


def _assert_usable(models, inst, before):
    """`inst` still shows `before` (EVERYTHING), steps exactly like an
    untouched twin, frees a state and resets to a fresh instance's values."""
    assert np.array_equal(inst.get(EVERYTHING), before, equal_nan=False)
    twin = _warm(models)
    inst.step(5, H)
    twin.step(5, H)
    assert np.array_equal(inst.get(OUTPUTS), twin.get(OUTPUTS))
    twin.close()
    state = inst.slave.getFMUstate()
    assert inst.status_of(inst.slave.freeFMUstate, state) == "ok"
    assert inst.status_of(inst.slave.reset) == "ok"
    fresh = Driven(models / FMU)
    assert np.array_equal(inst.get(EVERYTHING), fresh.get(EVERYTHING))
    fresh.close()


def test_serialized_state_layout_is_the_documented_one(models):
    inst = _warm(models)
    blob = _good_state(inst)
    assert len(blob) == VALUES + 8 * (len(inst.vr) + N_EXTRA)
    assert blob[:8] == b"MGSTA4\0\0"
    assert struct.unpack_from("<I", blob, MODE)[0] == LEGAL_MODES["StepComplete"]
    assert struct.unpack_from("<d", blob, TIME)[0] == 5 * H
    assert struct.unpack_from("<d", blob, _value_offset(inst, "v0[1]"))[0] == 0.25
    inst.close()


@pytest.mark.parametrize("name", [*HOSTILE, *MALFORMED])
def test_a_hostile_serialized_state_is_refused_and_changes_nothing(models, name):
    inst = _warm(models)
    before = inst.get(EVERYTHING)
    bad, reason = _hostile(inst, _good_state(inst), name)
    assert inst.status_of(inst.slave.deSerializeFMUstate, bad) == "error"
    errors = inst.errors()
    assert len(errors) == 1 and reason in errors[0], errors
    assert errors[0].startswith("fmi2DeSerializeFMUstate: ")
    _assert_usable(models, inst, before)
    inst.close()


@pytest.mark.parametrize("name", ["mode 0", "mode 0xffffffff", "p = 0.7", "input q[1] NaN",
                                  "extra state NaN"])
def test_set_fmu_state_refuses_a_state_corrupted_in_memory(models, name):
    """A host that writes into a state it got from fmi2GetFMUstate."""
    where, fmt, value, reason = HOSTILE[name]
    inst = _warm(models)
    before = inst.get(EVERYTHING)
    state = inst.slave.getFMUstate()
    raw = struct.pack(fmt, value)
    ctypes.memmove(state.value + where(inst), raw, len(raw))
    assert inst.status_of(inst.slave.setFMUstate, state) == "error"
    assert len(inst.errors()) == 1 and reason in inst.errors()[0]
    assert inst.errors()[0].startswith("fmi2SetFMUstate: ")
    assert inst.status_of(inst.slave.freeFMUstate, state) == "ok"
    _assert_usable(models, inst, before)
    inst.close()


@pytest.mark.parametrize("mode", LEGAL_MODES)
def test_a_state_in_any_legal_mode_restores_and_resets(models, mode):
    """Legal states are accepted (the checks refuse only what no call could
    produce); Reset and FreeFMUstate work from each mode."""
    inst = _warm(models)
    blob = _patched(_good_state(inst), MODE, "<I", LEGAL_MODES[mode])
    blob = _patched(blob, _value_offset(inst, "p"), "<d", 0.5)         # the upper limit
    state = inst.slave.deSerializeFMUstate(blob)
    inst.slave.setFMUstate(state)
    assert inst.get(["p"])[0] == 0.5 and list(inst.get(INPUTS)) == X
    stepping = inst.status_of(inst.step, 5, H)
    assert stepping == ("ok" if mode == "StepComplete" else "error")
    assert inst.status_of(inst.slave.freeFMUstate, state) == "ok"
    assert inst.status_of(inst.slave.reset) == "ok"
    assert inst.get(["p"])[0] == 0.4                                   # the paper's default
    inst.close()


def test_restored_outputs_are_recomputed_not_taken_from_the_bytes(models):
    """nu, u, s are computed from the checked values: forged ones in a
    state are never returned."""
    inst = _warm(models)
    expected = inst.get(OUTPUTS)
    blob = _good_state(inst)
    blob = _patched(blob, OUTPUTS_VALID, "<i", 1)
    for name in ("nu[1]", "u[2]", "s[3]"):
        blob = _patched(blob, _value_offset(inst, name), "<d", math.nan)
    inst.set(INPUTS, [0.0] * len(INPUTS))
    state = inst.slave.deSerializeFMUstate(blob)
    inst.slave.setFMUstate(state)
    assert np.array_equal(inst.get(OUTPUTS), expected)
    inst.slave.freeFMUstate(state)
    inst.close()


# --- item 20: a set call is applied whole or not at all -------------------------------------

BAD_BATCHES = {   # (mode, names, values, reason)
    "one bad parameter": ("before", ["k1", "k2", "p"], [40.0, 7.0, 0.7], "must lie in (0, 0.5]"),
    "v0 then NaN v0": ("before", ["v0[1]", "v0[2]"], [0.3, math.nan], "v0[2] = nan is not finite"),
    "one NaN input": ("step", ["q[1]", "q[2]", "dq[1]"], [0.5, math.nan, 1.0],
                      "input q[2] = nan is not finite"),
    "an input and a fixed parameter": ("step", ["q[1]", "k1"], [0.5, 40.0], "fixed parameter"),
    "an input and an output": ("step", ["q[1]", "nu[1]"], [0.5, 1.0], "nu[1] is an output"),
}


@pytest.mark.parametrize("case", BAD_BATCHES)
def test_a_set_call_with_one_bad_value_changes_nothing(models, case):
    mode, names, values, reason = BAD_BATCHES[case]
    twin, inst = Driven(models / FMU), Driven(models / FMU)   # the last one gets the log
    if mode == "step":
        inst.initialize(), twin.initialize()
        inst.set(INPUTS, X), twin.set(INPUTS, X)
    assert inst.status_of(inst.set, names, values) == "error"
    assert len(inst.errors()) == 1 and reason in inst.errors()[0]
    assert f"none of the {len(names)} values of this call was set" in inst.errors()[0]
    assert np.array_equal(inst.get(EVERYTHING), twin.get(EVERYTHING))
    if mode == "before":
        inst.initialize(), twin.initialize()
    inst.step(0, H), twin.step(0, H)
    assert np.array_equal(inst.get(EVERYTHING), twin.get(EVERYTHING))
    inst.close(), twin.close()


def test_a_batch_with_one_bad_value_reference_changes_nothing(models):
    twin, inst = Driven(models / FMU).initialize(), Driven(models / FMU).initialize()
    vrs = [inst.vr["q[1]"], 999, inst.vr["q[2]"]]
    assert inst.status_of(inst.slave.setReal, vrs, [0.5, 0.5, 0.5]) == "error"
    assert len(inst.errors()) == 1 and "no variable has value reference 999" in inst.errors()[0]
    assert np.array_equal(inst.get(EVERYTHING), twin.get(EVERYTHING))
    inst.close(), twin.close()


def test_a_good_batch_is_applied_whole(models):
    """The check-then-apply path still sets every value (v0 carried to v)."""
    inst = Driven(models / FMU)
    inst.set(["k1", "v0[1]", "v0[3]"], [40.0, 0.3, -0.1])
    assert list(inst.get(["k1", "v0[1]", "v0[3]", "v[1]", "v[3]"])) == [40.0, 0.3, -0.1, 0.3, -0.1]
    assert inst.errors() == []
    inst.close()


# --- the same checks on Integers and a model's extra state (the test model Counter) ---------

OK, ERROR = 0, 3
P, SZ = ctypes.c_void_p, ctypes.c_size_t
LOGGER = ctypes.CFUNCTYPE(None, P, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)


class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocateMemory", P), ("freeMemory", P),
                ("stepFinished", P), ("componentEnvironment", P)]


@pytest.fixture(scope="module")
def counter_lib(tmp_path_factory):
    dll = ctypes.CDLL(str(core_model.build(tmp_path_factory.mktemp("counter"))))
    dll.fmi2Instantiate.restype = P
    dll.fmi2Instantiate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                                    ctypes.c_char_p, P, ctypes.c_int, ctypes.c_int]
    for name, args in {"fmi2SetupExperiment": [P, ctypes.c_int, ctypes.c_double, ctypes.c_double,
                                               ctypes.c_int, ctypes.c_double],
                       "fmi2DoStep": [P, ctypes.c_double, ctypes.c_double, ctypes.c_int],
                       "fmi2GetFMUstate": [P, P], "fmi2SetFMUstate": [P, P],
                       "fmi2FreeFMUstate": [P, P], "fmi2SerializedFMUstateSize": [P, P, P],
                       "fmi2SerializeFMUstate": [P, P, P, SZ],
                       "fmi2DeSerializeFMUstate": [P, P, SZ, P],
                       "fmi2GetInteger": [P, P, SZ, P], "fmi2SetInteger": [P, P, SZ, P],
                       "fmi2GetReal": [P, P, SZ, P], "fmi2SetReal": [P, P, SZ, P],
                       "fmi2EnterInitializationMode": [P], "fmi2ExitInitializationMode": [P],
                       "fmi2Reset": [P], "fmi2FreeInstance": [P]}.items():
        getattr(dll, name).argtypes = args
    return dll


class Counter:
    """A Counter instance driven through ctypes, its log in `messages`."""

    def __init__(self, dll):
        self.dll, self.messages = dll, []
        self.callbacks = Callbacks(logger=LOGGER(self._log))
        self.c = dll.fmi2Instantiate(b"counter", 1, core_model.GUID.encode(), b"",
                                     ctypes.addressof(self.callbacks), 0, 0)
        assert self.c

    def _log(self, env, name, status, category, message):
        self.messages.append(message.decode())

    def call(self, name, *args):
        return getattr(self.dll, f"fmi2{name}")(self.c, *args)

    def initialize(self, steps=0):
        assert self.call("SetupExperiment", 0, 0.0, 0.0, 0, 0.0) == OK
        assert self.call("EnterInitializationMode") == OK
        assert self.call("ExitInitializationMode") == OK
        for k in range(steps):
            assert self.call("DoStep", k * 0.5, 0.5, 1) == OK
        return self

    def set_integers(self, values: dict) -> int:
        vrs = (ctypes.c_uint * len(values))(*(core_model.VR[n] for n in values))
        return self.call("SetInteger", vrs, len(values), (ctypes.c_int * len(values))(*values.values()))

    def integers(self, *names):
        out = (ctypes.c_int * len(names))()
        assert self.call("GetInteger", (ctypes.c_uint * len(names))(*(core_model.VR[n] for n in names)),
                         len(names), out) == OK
        return list(out)

    def reals(self, *names):
        out = (ctypes.c_double * len(names))()
        assert self.call("GetReal", (ctypes.c_uint * len(names))(*(core_model.VR[n] for n in names)),
                         len(names), out) == OK
        return list(out)

    def serialized(self) -> bytes:
        state, size = P(), SZ()
        assert self.call("GetFMUstate", ctypes.byref(state)) == OK
        assert self.call("SerializedFMUstateSize", state, ctypes.byref(size)) == OK
        data = ctypes.create_string_buffer(size.value)
        assert self.call("SerializeFMUstate", state, data, size) == OK
        assert self.call("FreeFMUstate", ctypes.byref(state)) == OK
        return data.raw

    def deserialize(self, blob: bytes):
        """(status, state) of fmi2DeSerializeFMUstate on `blob`."""
        state = P()
        data = ctypes.create_string_buffer(blob, len(blob))
        return self.call("DeSerializeFMUstate", data, len(blob), ctypes.byref(state)), state


def _counter_field(name):
    return VALUES + 8 * core_model.VR[name]


COUNTER_EXTRA = VALUES + 8 * len(core_model.VARIABLES)
COUNTER_HOSTILE = {  # name -> (offset, value, reason logged)
    "Integer n = 2.5": (_counter_field("n"), 2.5, "n = 2.5 is not an fmi2Integer"),
    "Integer n = 2^32 + 1": (_counter_field("n"), 4294967297.0, "n = 4294967297 is not an fmi2Integer"),
    "Integer n = 1e300": (_counter_field("n"), 1e300, "is not an fmi2Integer"),
    "Integer n = 0 (model's check)": (_counter_field("n"), 0.0, "n = 0 must be >= 1"),
    "Integer input k NaN": (_counter_field("k"), math.nan, "input k = nan is not an fmi2Integer"),
    "Real gain NaN": (_counter_field("gain"), math.nan, "gain = nan is not finite"),
    "Integer output count = -2^31 - 1": (_counter_field("count"), -2147483649.0,
                                         "count = -2147483649 is not an fmi2Integer"),
    "extra NaN (core)": (COUNTER_EXTRA, math.nan, "extra[0] = nan is not finite"),
    "extra -inf (core)": (COUNTER_EXTRA, -math.inf, "extra[0] = -inf is not finite"),
    "extra -1 (model)": (COUNTER_EXTRA, -1.0, "step count extra[0] is not a whole number"),
    "extra 0.5 (model)": (COUNTER_EXTRA, 0.5, "step count extra[0] is not a whole number"),
    "extra 2^31 (model)": (COUNTER_EXTRA, 2147483648.0, "step count extra[0] is not a whole number"),
}


def test_counter_state_layout(counter_lib):
    blob = Counter(counter_lib).initialize(steps=3).serialized()
    assert len(blob) == VALUES + 8 * (len(core_model.VARIABLES) + 1)
    assert blob[:8] == b"COUNT1\0\0" and struct.unpack_from("<d", blob, COUNTER_EXTRA)[0] == 3.0


@pytest.mark.parametrize("case", COUNTER_HOSTILE)
def test_counter_refuses_a_hostile_state(counter_lib, case):
    offset, value, reason = COUNTER_HOSTILE[case]
    inst = Counter(counter_lib).initialize(steps=3)
    assert inst.set_integers({"k": 5}) == OK
    blob = _patched(inst.serialized(), offset, "<d", value)
    status, state = inst.deserialize(blob)
    assert status == ERROR and state.value is None
    assert len(inst.messages) == 1 and reason in inst.messages[0]
    assert inst.messages[0].startswith("fmi2DeSerializeFMUstate: ")
    assert inst.integers("n", "k", "count") == [1, 5, 3]        # unchanged
    assert inst.reals("y") == [1 * 5 + 2.0 * 0.0]
    assert inst.call("DoStep", 1.5, 0.5, 1) == OK and inst.integers("count") == [4]
    assert inst.call("Reset") == OK and inst.integers("n", "k", "count") == [1, 0, 0]
    inst.call("FreeInstance")


def test_counter_accepts_the_extreme_legal_state(counter_lib):
    inst = Counter(counter_lib).initialize(steps=3)
    blob = _patched(inst.serialized(), _counter_field("n"), "<d", 2147483647.0)
    blob = _patched(blob, _counter_field("k"), "<d", -2147483648.0)
    blob = _patched(blob, COUNTER_EXTRA, "<d", 2147483647.0)
    status, state = inst.deserialize(blob)
    assert status == OK and inst.call("SetFMUstate", state) == OK
    assert inst.integers("n", "k", "count") == [2147483647, -2147483648, 2147483647]
    assert inst.call("DoStep", 1.5, 0.5, 1) == ERROR                 # the model's own limit
    assert inst.call("FreeFMUstate", ctypes.byref(state)) == OK
    inst.call("FreeInstance")


def test_counter_integer_batch_is_all_or_nothing(counter_lib):
    inst = Counter(counter_lib)
    assert inst.set_integers({"k": 5, "n": 0}) == ERROR
    assert inst.messages == ["n = 0 must be >= 1; none of the 2 values of this call was set"]
    assert inst.integers("k", "n") == [0, 1]
    assert inst.set_integers({"k": 5, "n": 3}) == OK and inst.integers("k", "n") == [5, 3]
    inst.call("FreeInstance")
