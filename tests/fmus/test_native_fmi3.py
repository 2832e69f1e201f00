"""The FMI 3.0 twins MGSTAControllerFMI3, OmniRobotFMI3 and ReferenceFMI3
(issue 25, contract items 1 and 2): the native C models on the core's FMI
3.0 glue.

Interface (the XML parsed here, against the FMI 2.0 native twin's): every
vector `v[1]..v[n]` one Float64/Int32 array `v` with <Dimension start="n"/>
at `v[1]`'s value reference, its causality, variability, description and
start values; the unit where all elements share it; the independent
variable time; ModelStructure Outputs and InitialUnknowns per array with
the twin's dependencies mapped to arrays; the FMI 3.0 platform folder, the
buildDescription.xml of the shipped sources; fmpy.validation finds no
problem; only (and every) fmi3* function of fmi3Functions.h is exported.

Behaviour: driven call by call by FMPy's FMU3Slave, each equals its FMI
2.0 twin (FMU2Slave) bit for bit on every output at every step (same
inputs; the same C maths by construction), also in fmpy.simulate_fmu;
refusals log the FMI 2.0 twin's reasons and change nothing; an array-size
mismatch, an array element's value reference, setting time, event mode
are refused with their reasons; the FMU state round trip (get, set,
serialize, deserialize) continues exactly, and a serialized state is the
FMI 2.0 twin's byte for byte. No Python: the FMI 3.0 closed loop in a C
host (hosts/loop3_host.c, arrays linked whole) prints the rows of the FMI
2.0 closed loop in the FMI 2.0 C host (hosts/loop_host.c) bit for bit.

Release (slow, zig): the binaries of `--platforms all` in the FMI 3.0
platform folders, each exporting exactly the fmi3* functions; their
closed loop in the FMI 3.0 C loop host (compiled by zig) under qemu-aarch64
bit for bit and under Wine within 4 ulp the x86_64-linux loop.
"""
import ctypes
import math
import re
import subprocess
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi3 import fmi3Float64, fmi3ValueReference
from fmpy.validation import validate_fmu

from hosts.c_host import (LOOP3_HOST, LOOP_HOST, build_cross_host, build_host, extract_fmu,
                          run_loop)
from hosts.fmu3_driver import Driven3
from hosts.fmu_driver import Driven
from mgsta_cosim.fmus import FMI3_FMUS, NATIVE_FMUS
from mgsta_cosim.fmus.native_build import build_native, native_sources
from mgsta_cosim.fmus.platforms import RELEASE
from mgsta_cosim.fmus.toolchain import fmi_headers
from test_native_platforms import qemu, windows_path, wine

H = 1e-3
TWINS = {spec.name: next(n.name for n in NATIVE_FMUS if n.twin == spec.twin) for spec in FMI3_FMUS}
"""FMI 3.0 FMU -> its FMI 2.0 native twin."""
NAMES = list(TWINS)
CONTROLLER, ROBOT, REFERENCE = NAMES


def md_root(fmu) -> ET.Element:
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def groups(root2: ET.Element) -> dict[str, list[ET.Element]]:
    """The FMI 2.0 twin's ScalarVariables by vector name (`q` for q[1..3])."""
    out: dict[str, list] = {}
    for sv in root2.find("ModelVariables"):
        out.setdefault(sv.get("name").split("[")[0], []).append(sv)
    return out


# --- interface -------------------------------------------------------------

@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_finds_no_problem(models, name):
    assert validate_fmu(str(models / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", NAMES)
def test_vectors_are_arrays_of_the_twins_elements(models, name):
    root3, root2 = md_root(models / f"{name}.fmu"), md_root(models / f"{TWINS[name]}.fmu")
    assert root3.get("fmiVersion") == "3.0" and root2.get("fmiVersion") == "2.0"
    by_vector = groups(root2)
    variables = [v for v in root3.find("ModelVariables") if v.get("causality") != "independent"]
    assert [v.get("name") for v in variables] == list(by_vector)
    types = {"Real": "Float64", "Integer": "Int32"}
    for var in variables:
        elements = by_vector[var.get("name")]
        first = elements[0]
        assert var.get("valueReference") == first.get("valueReference")
        assert var.tag == types[first[0].tag]
        for key in ("causality", "variability", "description"):
            assert var.get(key) == first.get(key), (var.get("name"), key)
        dims = var.findall("Dimension")
        if first.get("name").endswith("]"):
            assert [d.attrib for d in dims] == [{"start": str(len(elements))}]
        else:
            assert dims == [] and len(elements) == 1
        starts = [e[0].get("start") for e in elements]
        assert var.get("start") == (None if starts[0] is None else " ".join(starts))
        units = {e[0].get("unit") for e in elements}
        assert var.get("unit") == (units.pop() if len(units) == 1 else None)
    [time] = [v for v in root3.find("ModelVariables") if v.get("causality") == "independent"]
    assert time.get("name") == "time" and int(time.get("valueReference")) == sum(
        map(len, by_vector.values()))


def test_the_controllers_arrays_as_the_contract_says(models):
    """Hand-checked facts: q (m, m, rad) has no unit, nu is in V; nu, u, s
    and iterations depend on the four input arrays, v on none."""
    root = md_root(models / f"{CONTROLLER}.fmu")
    var = {v.get("name"): v for v in root.find("ModelVariables")}
    assert (var["q"].get("valueReference"), var["q"].get("unit")) == ("0", None)
    assert var["q"].find("Dimension").get("start") == "3"
    assert (var["nu"].get("unit"), var["nu"].find("Dimension").get("start")) == ("V", "4")
    assert var["k1"].find("Dimension") is None and var["sample_steps"].tag == "Int32"
    structure = root.find("ModelStructure")
    assert [e.tag for e in structure] == ["Output"] * 5 + ["InitialUnknown"] * 5
    inputs = " ".join(var[n].get("valueReference") for n in ("q", "dq", "qd", "dqd"))
    deps = {e.get("valueReference"): e.get("dependencies") for e in structure.findall("Output")}
    assert deps == {var[n].get("valueReference"): inputs for n in ("nu", "u", "s", "iterations")} \
        | {var["v"].get("valueReference"): ""}


@pytest.mark.parametrize("name", NAMES)
def test_model_structure_is_the_twins_per_array(models, name):
    root3, root2 = md_root(models / f"{name}.fmu"), md_root(models / f"{TWINS[name]}.fmu")
    sv = list(root2.find("ModelVariables"))
    first = {}  # FMI 2.0 vr -> its array's vr
    for elements in groups(root2).values():
        for e in elements:
            first[e.get("valueReference")] = elements[0].get("valueReference")

    def arrays(kind):
        out = {}
        for u in root2.find("ModelStructure").find(kind):
            vr = first[sv[int(u.get("index")) - 1].get("valueReference")]
            deps = u.get("dependencies")
            out.setdefault(vr, set()).update(
                () if deps is None else (first[sv[int(k) - 1].get("valueReference")]
                                         for k in deps.split()))
        return out

    structure = root3.find("ModelStructure")
    for kind, tag in (("Outputs", "Output"), ("InitialUnknowns", "InitialUnknown")):
        got = {e.get("valueReference"): set((e.get("dependencies") or "").split())
               for e in structure.findall(tag)}
        assert got == arrays(kind)
    for attribute in ("UnitDefinitions", "DefaultExperiment"):
        assert ET.tostring(root3.find(attribute)) == ET.tostring(root2.find(attribute))
    cs = root3.find("CoSimulation").attrib
    assert cs["modelIdentifier"] == name and cs["canGetAndSetFMUState"] == "true"
    assert cs["canSerializeFMUState"] == "true" and cs["needsExecutionTool"] == "false"
    assert root3.get("instantiationToken").startswith("{")


@pytest.mark.parametrize("name", NAMES)
def test_binaries_and_build_description(models, name):
    with zipfile.ZipFile(models / f"{name}.fmu") as z:
        names = z.namelist()
        build = ET.fromstring(z.read("sources/buildDescription.xml"))
    assert [n for n in names if n.startswith("binaries/")] == [f"binaries/x86_64-linux/{name}.so"]
    [spec] = [s for s in FMI3_FMUS if s.name == name]
    c_files = [p.name for p in native_sources(spec) if p.suffix == ".c"]
    listed = [f.get("name") for f in build.iter("SourceFile")]
    assert listed == c_files and "fmi3_core.c" in listed and "fmi2_core.c" not in listed
    assert build.find("BuildConfiguration").get("modelIdentifier") == name
    assert {f"sources/{n}" for n in ("fmi3Functions.h", "model_variables.h", "core_shared.h")} \
        <= set(names)


@pytest.mark.parametrize("name", NAMES)
def test_every_fmi3_function_and_nothing_else_is_exported(models, tmp_path, name):
    with zipfile.ZipFile(models / f"{name}.fmu") as z:
        library = z.extract(f"binaries/x86_64-linux/{name}.so", tmp_path)
    out = subprocess.run(["nm", "-D", "--defined-only", library], check=True,
                         capture_output=True, text=True).stdout
    exported = {line.split()[-1] for line in out.splitlines() if line.split()[-2] in "TDBRWVi"}
    declared = set(re.findall(r"FMI3_Export \w+TYPE\s+(fmi3\w+);",
                              (fmi_headers() / "fmi3Functions.h").read_text()))
    assert len(declared) > 70 and exported == declared


# --- bit for bit with the FMI 2.0 twin ------------------------------------

def controller_inputs(k: int) -> dict:
    t = k * H
    return {"q[1]": 0.2 * math.sin(t), "q[2]": 0.1 * math.cos(2 * t), "q[3]": -0.4 + 0.3 * t,
            "dq[1]": 0.2 * math.cos(t), "dq[2]": -0.2 * math.sin(2 * t), "dq[3]": 0.3,
            "qd[1]": 1.0, "qd[2]": 0.5 * t, "qd[3]": 0.0, "dqd[1]": 0.0, "dqd[2]": 0.5,
            "dqd[3]": 0.1 * math.sin(3 * t)}


def robot_inputs(k: int) -> dict:
    t = k * H
    return {"nu[1]": 5.0 * math.sin(t), "nu[2]": -3.0, "nu[3]": 2.5 * math.cos(2 * t),
            "nu[4]": 0.5, "w[1]": 0.1, "w[2]": -0.2 * t, "w[3]": 0.0}


def vector(name, n):
    return [f"{name}[{i}]" for i in range(1, n + 1)]


CASES = {  # id -> (FMI 3.0 FMU, parameters, inputs at step k, outputs, step h)
    "controller-explicit": (CONTROLLER, {"k1": 30.0, "p": 0.4}, controller_inputs,
                            vector("nu", 4) + vector("u", 3) + vector("s", 3) + vector("v", 3), H),
    "controller-implicit-sampled": (
        CONTROLLER, {"discretization": 2, "sample_steps": 3, "h": 3 * H, "k2": 40.0},
        controller_inputs, vector("nu", 4) + vector("v", 3) + ["iterations[1]"], H),
    "robot-rk4-sensors": (
        ROBOT, {"integrator": 2, "substeps": 4, "q0[3]": 0.2, "w_amp[1]": 0.3, "w_freq[1]": 2.0,
                "noise_q[1]": 1e-3, "noise_dq[3]": 2e-3, "noise_seed": 7, "quant_q[2]": 1e-4,
                "delay_steps": 3, "payload_mass": 1.5, "payload_time": 0.05,
                "effectiveness[2]": 0.5, "fault_time": 0.1, "nu_max": 4.0},
        robot_inputs, vector("q", 3) + vector("dq", 3) + vector("qm", 3) + vector("dqm", 3)
        + vector("nu_applied", 4), H),
    "reference-circle": (REFERENCE, {"shape": 2, "radius": 0.9, "omega": 1.5, "center[2]": -0.5,
                                     "start[3]": 0.25},
                         lambda k: {}, vector("qd", 3) + vector("dqd", 3), H),
}


def run_fmi2(fmu, parameters, inputs, outputs, h, steps):
    """Rows of `outputs` at t_0..t_steps of the FMI 2.0 FMU through FMU2Slave."""
    driven = Driven(fmu, "fmi2").initialize(**parameters)
    rows = []
    try:
        for k in range(steps + 1):
            row = inputs(k)
            if row:
                driven.set(list(row), list(row.values()))
            rows.append(driven.get(outputs))
            if k < steps:
                driven.step(k, h)
        assert driven.errors() == []
    finally:
        driven.close()
    return np.array(rows)


def run_fmi3(fmu, parameters, inputs, outputs, h, steps):
    """Rows of `outputs` at t_0..t_steps of the FMI 3.0 FMU through FMU3Slave,
    with every doStep's out-arguments checked."""
    driven = Driven3(fmu, instantiate={})
    driven.initialize(**parameters)
    rows = []
    try:
        for k in range(steps + 1):
            driven.set_elements(inputs(k))
            rows.append(driven.get_elements(outputs))
            if k < steps:
                assert driven.step(k, h) == (False, False, False, k * h + h)
        assert driven.errors() == []
    finally:
        driven.close()
    return np.array(rows)


@pytest.mark.parametrize("case", CASES)
def test_fmi3_equals_its_fmi2_twin_bit_for_bit(models, case):
    name, parameters, inputs, outputs, h = CASES[case]
    three = run_fmi3(models / f"{name}.fmu", parameters, inputs, outputs, h, 300)
    two = run_fmi2(models / f"{TWINS[name]}.fmu", parameters, inputs, outputs, h, 300)
    assert three.shape == (301, len(outputs)) and np.ptp(three, axis=0).max() > 1e-3
    assert np.array_equal(three, two)


@pytest.mark.parametrize("name", NAMES)
def test_simulate_fmu_equals_the_twins_run(models, name):
    """fmpy.simulate_fmu on both, the same start values (arrays whole for
    the FMI 3.0 one): every output element equal at every output time."""
    starts = {CONTROLLER: {"k1": 30.0, "q": [0.2, 0.0, -0.4], "qd": [1.0, 0.5, 0.0],
                           "dqd": [0.0, 0.0, 0.3]},
              ROBOT: {"nu": [5.0, -3.0, 2.5, 0.5], "integrator": 2, "q0": [0.0, 0.0, 0.2]},
              REFERENCE: {"shape": 2, "radius": 0.9, "omega": 1.5}}[name]
    flat = {}
    for key, value in starts.items():
        flat.update({f"{key}[{i}]": x for i, x in enumerate(value, 1)} if isinstance(value, list)
                    else {key: value})
    options = dict(stop_time=0.5, step_size=H, output_interval=H, fmi_type="CoSimulation")
    three = simulate_fmu(str(models / f"{name}.fmu"), start_values=starts, **options)
    two = simulate_fmu(str(models / f"{TWINS[name]}.fmu"), start_values=flat, **options)
    assert np.array_equal(three["time"], two["time"]) and len(two) == 501
    compared = 0
    for field in three.dtype.names[1:]:
        values = three[field].reshape(len(three), -1)
        columns = [f"{field}[{i}]" for i in range(1, values.shape[1] + 1)]
        if columns[0] not in two.dtype.names:
            columns = [field]
        for j, column in enumerate(columns):
            assert np.array_equal(values[:, j], two[column]), column
            compared += 1
    assert compared >= 6 and max(np.ptp(two[c]) for c in two.dtype.names[1:]) > 0.01


# --- refusals ---------------------------------------------------------------

@pytest.fixture
def pair(models):
    """A controller of each version, instantiated and initialized."""
    three = Driven3(models / f"{CONTROLLER}.fmu", instantiate={}).initialize()
    two = Driven(models / f"{TWINS[CONTROLLER]}.fmu", "fmi2").initialize()
    yield three, two
    three.close()
    two.close()


@pytest.fixture
def initializing(models):
    """A controller of each version in initialization mode (parameters settable)."""
    three = Driven3(models / f"{CONTROLLER}.fmu", instantiate={})
    two = Driven(models / f"{TWINS[CONTROLLER]}.fmu", "fmi2")
    three.slave.enterInitializationMode(startTime=0.0)
    two.slave.setupExperiment(startTime=0.0)
    two.slave.enterInitializationMode()
    yield three, two
    three.close()
    two.close()


BAD = [("k1", [-1.0]), ("p", [0.7]), ("q", [0.0, math.nan, 1.0]), ("discretization", [7]),
       ("Theta", [1.0, 0.0, 2.0])]


@pytest.mark.parametrize("name,values", BAD)
def test_bad_values_are_refused_with_the_twins_reason(initializing, name, values):
    three, two = initializing
    before = three.get(name)
    assert three.status_of(three.set, name, values) == "error"
    names = [name] if len(values) == 1 else vector(name, len(values))
    setter = two.set_integer if name == "discretization" else two.set
    assert two.status_of(setter, names, values) == "error"
    assert three.errors() == two.errors() and len(three.errors()) == 1
    assert three.get(name) == before


def test_a_fixed_parameter_names_fmi3_exit_initialization(pair):
    three, _ = pair
    assert three.status_of(three.set, "k1", [2.0]) == "error"
    assert three.errors() == ["k1 is a fixed parameter: set it before "
                              "fmi3ExitInitializationMode"]


def test_an_array_size_mismatch_is_refused(pair):
    three, _ = pair
    q = three.variables["q"].valueReference
    vr = (fmi3ValueReference * 1)(q)
    values = (fmi3Float64 * 2)(1.0, 2.0)
    before = three.get("q")
    slave = three.slave
    assert three.status_of(slave.fmi3SetFloat64, slave.component, vr, 1, values, 2) == "error"
    assert three.status_of(slave.getFloat64, [q], 2) == "error"
    assert three.errors() == [f"fmi3{f}Float64: nValues is 2, but the 1 variables hold 3 values"
                              for f in ("Set", "Get")]
    assert three.get("q") == before


def test_element_references_and_time_are_refused_as_fmi3_variables(pair):
    three, _ = pair
    time = three.variables["time"].valueReference
    assert three.status_of(three.slave.setFloat64, [1], [0.0]) == "error"
    assert three.status_of(three.slave.setFloat64, [time], [1.0]) == "error"
    assert three.status_of(three.slave.getInt32, [time], 1) == "error"
    assert three.errors() == ["no variable has value reference 1",
                              "fmi3SetFloat64: time is the independent variable and cannot be set",
                              "fmi3GetInt32: time is the independent variable, a Float64"]
    three.step(0, H)
    three.step(1, H)
    assert three.slave.getFloat64([time]) == [1 * H + H]


def test_event_mode_and_other_interfaces_are_refused_with_a_reason(models):
    driven = Driven3(models / f"{CONTROLLER}.fmu")
    try:
        with pytest.raises(Exception, match="Failed to instantiate"):
            driven.instantiate(eventModeUsed=True)
        assert driven.errors() == ["fmi3InstantiateCoSimulation: eventModeUsed is not supported "
                                   "(hasEventMode=false: the FMU has no events)"]
        driven.instantiate(earlyReturnAllowed=True)
        driven.initialize()
        assert driven.status_of(driven.slave.enterEventMode) == "error"
        assert driven.status_of(driven.slave.enterStepMode) == "error"
        assert driven.step(0, H) == (False, False, False, H)
        assert [e.split(":")[0] for e in driven.errors()[1:]] == ["fmi3EnterEventMode",
                                                                   "fmi3EnterStepMode"]
        assert all("not supported" in e for e in driven.errors())
    finally:
        driven.close()


# --- FMU state --------------------------------------------------------------

def test_state_round_trip_and_bytes_equal_the_twins(pair):
    """Get a state at t_50, run on to t_100; restore it (directly and from
    its serialization) and run again: the same outputs bit for bit. The
    serialized ModelState equals the FMI 2.0 twin's after the same calls."""
    three, two = pair
    outputs = vector("nu", 4) + vector("v", 3)

    def run(driven, first, last, get):
        rows = []
        for k in range(first, last):
            row = controller_inputs(k)
            if isinstance(driven, Driven3):
                driven.set_elements(row)
            else:
                driven.set(list(row), list(row.values()))
            rows.append(get(outputs))
            driven.step(k, H)
        return np.array(rows)

    run(three, 0, 50, three.get_elements)
    run(two, 0, 50, two.get)
    state = three.slave.getFMUState()
    bytes3 = three.slave.serializeFMUState(state)
    bytes2 = two.slave.serializeFMUstate(two.slave.getFMUstate())
    assert len(bytes3) > 400 and bytes3 == bytes2
    ahead = run(three, 50, 100, three.get_elements)
    three.slave.setFMUState(state)
    again = run(three, 50, 100, three.get_elements)
    restored = three.slave.deserializeFMUState(bytes3)
    three.slave.setFMUState(restored)
    from_bytes = run(three, 50, 100, three.get_elements)
    assert np.ptp(ahead, axis=0).max() > 1e-3
    assert np.array_equal(again, ahead) and np.array_equal(from_bytes, ahead)
    three.slave.freeFMUState(state)
    three.slave.freeFMUState(restored)
    assert three.errors() == []


def test_a_foreign_or_damaged_serialization_is_refused(pair):
    three, _ = pair
    state = three.slave.getFMUState()
    good = three.slave.serializeFMUState(state)
    three.slave.freeFMUState(state)
    damaged = bytearray(good)
    damaged[8:12] = (3).to_bytes(4, "little")  # mode 3: no FMI state
    buffer = (ctypes.c_uint8 * len(damaged)).from_buffer_copy(damaged)
    handle = ctypes.c_void_p()
    slave = three.slave
    assert three.status_of(slave.fmi3DeserializeFMUState, slave.component, buffer,
                           len(damaged), ctypes.byref(handle)) == "error"
    assert three.status_of(slave.fmi3DeserializeFMUState, slave.component, buffer,
                           len(damaged) - 1, ctypes.byref(handle)) == "error"
    assert three.errors()[0].startswith("fmi3DeserializeFMUState: mode 3 is not one of the FMI "
                                        "states Instantiated (1), InitializationMode (2), "
                                        "StepMode (4)")
    assert three.errors()[1] == (f"fmi3DeserializeFMUState: {len(damaged) - 1} bytes are not a "
                                 "serialized state of this model")


# --- the closed loop in C ---------------------------------------------------

LOOP = (ROBOT, CONTROLLER, REFERENCE)
"""The closed loop's FMUs in the loop hosts, as ClosedLoopNative.ssp connects
the FMI 2.0 ones: the plant's measurements and the reference into the
controller (direct feedthrough), then the controller's nu into the plant."""
LINKS = [((0, "qm"), (1, "q")), ((0, "dqm"), (1, "dq")), ((2, "qd"), (1, "qd")),
         ((2, "dqd"), (1, "dqd")), ((1, "nu"), (0, "nu"))]
SHOWN = [(0, "q"), (1, "nu")]
LOOP_N = 1000


def loop_fmu(fmu, folder, name_folder=str) -> tuple:
    """The loop host's entry of FMI 3.0 `fmu` unzipped into `folder`: (folder
    as the host names it, identifier, token, {variable: "vr:n"})."""
    token, _ = extract_fmu(fmu, folder)
    driven = Driven3(fmu)
    ports = {v: f"{driven.variables[v].valueReference}:{driven.size(v)}" for v in driven.variables}
    driven.close()
    return name_folder(folder), fmu.stem, token, ports


def test_c_loop_host_fmi3_prints_the_fmi2_loops_rows(models, tmp_path):
    """The three FMI 3.0 twins in the FMI 3.0 C loop host (arrays linked
    whole), 1000 steps of 1 ms: the plant's q and the controller's nu equal
    the FMI 2.0 loop's (element by element in the FMI 2.0 loop host) at
    every point."""
    fmus3 = [loop_fmu(models / f"{name}.fmu", tmp_path / name) for name in LOOP]
    fmus2 = []
    for name in LOOP:
        guid, vr = extract_fmu(models / f"{TWINS[name]}.fmu", tmp_path / TWINS[name])
        fmus2.append((str(tmp_path / TWINS[name]), TWINS[name], guid, vr))

    def size(a, x):
        return int(fmus3[a][3][x].split(":")[1])
    links2 = [((a, f"{x}[{i}]"), (b, f"{y}[{i}]")) for (a, x), (b, y) in LINKS
              for i in range(1, size(a, x) + 1)]
    outputs2 = [(a, f"{x}[{i}]") for a, x in SHOWN for i in range(1, size(a, x) + 1)]
    rows3 = run_loop(build_host(tmp_path, LOOP3_HOST), fmus3, LINKS, SHOWN, LOOP_N, H)
    rows2 = run_loop(build_host(tmp_path, LOOP_HOST), fmus2, links2, outputs2, LOOP_N, H)
    assert rows3.shape == (LOOP_N + 1, 7) and np.ptp(rows3, axis=0).min() > 0.01
    assert np.array_equal(rows3, rows2)


# --- the release platforms (zig) ------------------------------------------

@pytest.fixture(scope="module")
def release3(models, tmp_path_factory):
    """Folder of the FMI 3.0 twins built for every platform (`--platforms all`)."""
    pytest.importorskip("ziglang", reason="cross-compiling needs zig: pip install ziglang")
    dest = tmp_path_factory.mktemp("release3")
    for spec in FMI3_FMUS:
        build_native(spec, dest, models / f"{spec.twin}.fmu", RELEASE)
    return dest


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_release_binaries_in_the_fmi3_platform_folders(release3, name):
    """x86_64-linux, aarch64-linux, x86_64-windows and one thin dylib each in
    x86_64-darwin and aarch64-darwin (FMI 3.0 has no universal folder);
    every one exports exactly the fmi3* functions of fmi3Functions.h."""
    lief = pytest.importorskip("lief", reason="the export tables are read with lief")
    lief.logging.disable()
    declared = set(re.findall(r"FMI3_Export \w+TYPE\s+(fmi3\w+);",
                              (fmi_headers() / "fmi3Functions.h").read_text()))
    with zipfile.ZipFile(release3 / f"{name}.fmu") as z:
        binaries = {n.split("/")[1]: z.read(n) for n in z.namelist() if n.startswith("binaries/")}
    assert sorted(binaries) == ["aarch64-darwin", "aarch64-linux", "x86_64-darwin",
                                "x86_64-linux", "x86_64-windows"]
    for folder, machine in (("x86_64-linux", lief.ELF.ARCH.X86_64),
                            ("aarch64-linux", lief.ELF.ARCH.AARCH64)):
        elf = lief.ELF.parse(list(binaries[folder]))
        assert elf.header.machine_type == machine
        assert {s.name for s in elf.exported_symbols} == declared, folder
    pe = lief.PE.parse(list(binaries["x86_64-windows"]))
    assert {e.name for e in pe.get_export().entries} == declared
    for folder, cpu in (("x86_64-darwin", "CPU_TYPE.X86_64"), ("aarch64-darwin", "CPU_TYPE.ARM64")):
        assert binaries[folder][:4] == b"\xcf\xfa\xed\xfe"  # thin 64-bit Mach-O
        fat = lief.MachO.parse(list(binaries[folder]))  # kept: its slices live in it
        assert fat.size == 1
        macho = fat.at(0)
        assert str(macho.header.cpu_type) == cpu
        assert {s.name for s in macho.exported_symbols} - {"__mh_dylib_header", "___dso_handle"} \
            == {f"_{s}" for s in declared}


@pytest.fixture(scope="module")
def release_loop(release3, tmp_path_factory):
    """The loop host's entries of the unzipped release FMUs and the rows of
    their x86_64-linux closed loop here."""
    folder = tmp_path_factory.mktemp("loop3")
    fmus = [loop_fmu(release3 / f"{name}.fmu", folder / name) for name in LOOP]
    rows = run_loop(build_host(folder, LOOP3_HOST), fmus, LINKS, SHOWN, LOOP_N, H)
    return fmus, rows


@pytest.mark.slow
def test_release_closed_loop_under_qemu_is_the_x86_64_loop(release_loop, tmp_path):
    """The aarch64-linux binaries' FMI 3.0 closed loop, bit for bit."""
    runner, env = qemu()
    fmus, expected = release_loop
    exe = build_cross_host(tmp_path, "aarch64-linux", LOOP3_HOST)
    rows = run_loop(exe, fmus, LINKS, SHOWN, LOOP_N, H, runner=runner, env=env)
    assert np.array_equal(rows, expected)


@pytest.mark.slow
def test_release_closed_loop_under_wine_is_the_x86_64_loop(release_loop, tmp_path):
    """The x86_64-windows DLLs' FMI 3.0 closed loop, within 4 ulp of each
    column's scale (the FMI 2.0 DLLs' bound: Windows' sin/cos)."""
    runner, env = wine(tmp_path)
    fmus, expected = release_loop
    exe = build_cross_host(tmp_path, "win64", LOOP3_HOST)
    named = [(windows_path(Path(folder)), *rest) for folder, *rest in fmus]
    rows = run_loop(exe, named, LINKS, SHOWN, LOOP_N, H, runner=runner, env=env)
    bound = 4 * np.spacing(np.abs(expected).max(axis=0))
    assert (np.abs(rows - expected) <= bound).all()
