"""OmniRobotNative.fmu and ReferenceNative.fmu have exactly the interface
of OmniRobot.fmu and Reference.fmu (variables, value references,
causalities, variability, start values, ModelStructure, parameter checks
and their reasons), are valid for fmpy, need no execution tool and ship
their C sources."""
import math
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from hosts.fmu_driver import Driven, interface, structure
from mgsta_cosim.fmus import NATIVE_FMUS, REFERENCE_NATIVE, ROBOT_NATIVE
from mgsta_cosim.fmus.native_build import native_sources

TWINS = {ROBOT_NATIVE: "OmniRobot", REFERENCE_NATIVE: "Reference"}
MODEL_FILES = {ROBOT_NATIVE: {"robot_model.c", "robot_fmu.c", "fmi2_core.c"},
               REFERENCE_NATIVE: {"reference_fmu.c", "fmi2_core.c"}}


def _descriptions(models, native):
    return (read_model_description(str(models / f"{TWINS[native]}.fmu")),
            read_model_description(str(models / f"{native}.fmu")))


@pytest.mark.parametrize("native", TWINS)
def test_same_variables_and_modelstructure(models, native):
    py, nat = _descriptions(models, native)
    assert interface(nat) == interface(py)
    assert structure(nat.outputs) == structure(py.outputs)
    assert structure(nat.initialUnknowns) == structure(py.initialUnknowns)
    assert all(deps == [] for _, deps in structure(nat.outputs))  # no direct feedthrough


def test_the_plant_interface_is_the_readme_table(models):
    """The plant's variables as docs/fmus.md states them, by causality."""
    py, nat = _descriptions(models, ROBOT_NATIVE)
    by = {}
    for v in nat.modelVariables:
        by.setdefault(v.causality, []).append(v.name.split("[")[0])
    assert sorted(set(by["input"])) == ["nu", "w"]
    assert sorted(set(by["output"])) == ["dq", "dqm", "nu_applied", "q", "qm"]
    types = {v.name: v.type for v in nat.modelVariables}
    assert {types[n] for n in ("integrator", "substeps", "noise_seed", "delay_steps")} \
        == {"Integer"}
    # 57 + nu_max, noise_q[3], noise_dq[3], noise_seed, quant_q[3], quant_dq[3],
    # delay_steps, qm[3], dqm[3], nu_applied[4]
    assert len(nat.modelVariables) == len(py.modelVariables) == 82


@pytest.mark.parametrize("native", TWINS)
def test_fmpy_validate_finds_no_problem(models, native):
    assert validate_fmu(str(models / f"{native}.fmu")) == []


@pytest.mark.parametrize("native", TWINS)
def test_no_execution_tool_and_shipped_sources(models, native):
    nat = _descriptions(models, native)[1]
    cs = nat.coSimulation
    assert (cs.modelIdentifier, cs.needsExecutionTool) == (native, False)
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    [sources] = nat.buildConfigurations[0].sourceFileSets
    [spec] = [s for s in NATIVE_FMUS if s.name == native]
    shipped = [p.name for p in native_sources(spec)]
    assert sources.sourceFiles == [n for n in shipped if n.endswith(".c")]
    assert MODEL_FILES[native] == set(sources.sourceFiles)
    names = zipfile.ZipFile(models / f"{native}.fmu").namelist()
    assert {f"sources/{n}" for n in shipped + ["model_variables.h"]} <= set(names)
    assert not [n for n in names if n.endswith(".py") or "pythonfmu" in n]


@pytest.mark.parametrize("native", TWINS)
def test_start_values_read_back_equal(models, native):
    """Every variable after initialization: the C table against the Python
    slave's own defaults (Reals and Integers)."""
    md = _descriptions(models, native)[0]
    reals = [v.name for v in md.modelVariables if v.type == "Real"]
    integers = [v.name for v in md.modelVariables if v.type == "Integer"]
    values = {}
    for fmu in (TWINS[native], native):
        inst = Driven(models / f"{fmu}.fmu").initialize()
        values[fmu] = (list(inst.get(reals)), inst.get_integer(integers))
        inst.close()
    assert values[native] == values[TWINS[native]]
    # integrator, substeps, noise_seed, delay_steps; shape
    assert values[native][1] == ([1, 1, 1, 0] if native == ROBOT_NATIVE else [1])


NAN, INF = math.nan, math.inf
FINITE, POSITIVE, NONNEGATIVE = "is not finite", "must be > 0", "must be >= 0"
BAD = [  # (FMU, variable, value, the reason the issue / docs/fmus.md states)
    (ROBOT_NATIVE, "m1", 0.0, POSITIVE), (ROBOT_NATIVE, "m2", -1.0, POSITIVE),
    (ROBOT_NATIVE, "J1", NAN, FINITE), (ROBOT_NATIVE, "L", INF, FINITE),
    (ROBOT_NATIVE, "r", 0.0, POSITIVE), (ROBOT_NATIVE, "ka", -0.013, POSITIVE),
    (ROBOT_NATIVE, "ra", -INF, FINITE), (ROBOT_NATIVE, "re", 0.0, POSITIVE),
    (ROBOT_NATIVE, "J2", -1e-9, NONNEGATIVE), (ROBOT_NATIVE, "J3", NAN, FINITE),
    (ROBOT_NATIVE, "Jm", -5.7e-7, NONNEGATIVE), (ROBOT_NATIVE, "l1", -0.1, NONNEGATIVE),
    (ROBOT_NATIVE, "l2", INF, FINITE), (ROBOT_NATIVE, "fv[2]", -1e-4, NONNEGATIVE),
    (ROBOT_NATIVE, "fd[3]", NAN, FINITE), (ROBOT_NATIVE, "q0[1]", INF, FINITE),
    (ROBOT_NATIVE, "dq0[3]", NAN, FINITE), (ROBOT_NATIVE, "w_amp[1]", NAN, FINITE),
    (ROBOT_NATIVE, "w_freq[2]", INF, FINITE), (ROBOT_NATIVE, "w_phase[3]", -INF, FINITE),
    (ROBOT_NATIVE, "nu[1]", NAN, FINITE), (ROBOT_NATIVE, "w[3]", INF, FINITE),
    (ROBOT_NATIVE, "integrator", 0, "must be one of 1 (explicit Euler), 2 (RK4)"),
    (ROBOT_NATIVE, "integrator", 3, "must be one of 1 (explicit Euler), 2 (RK4)"),
    (ROBOT_NATIVE, "integrator", -2147483648, "must be one of 1 (explicit Euler), 2 (RK4)"),
    (ROBOT_NATIVE, "substeps", 0, "must lie in [1, 10000]"),
    (ROBOT_NATIVE, "substeps", 10001, "must lie in [1, 10000]"),
    (ROBOT_NATIVE, "substeps", -5, "must lie in [1, 10000]"),
    (ROBOT_NATIVE, "substeps", 2147483647, "must lie in [1, 10000]"),
    (ROBOT_NATIVE, "nu_max", -1.0, NONNEGATIVE), (ROBOT_NATIVE, "nu_max", INF, FINITE),
    (ROBOT_NATIVE, "noise_q[1]", -1e-4, NONNEGATIVE), (ROBOT_NATIVE, "noise_dq[3]", NAN, FINITE),
    (ROBOT_NATIVE, "quant_q[2]", -1e-3, NONNEGATIVE), (ROBOT_NATIVE, "quant_dq[1]", INF, FINITE),
    (ROBOT_NATIVE, "delay_steps", -1, "must lie in [0, 1000]"),
    (ROBOT_NATIVE, "delay_steps", 1001, "must lie in [0, 1000]"),
    (REFERENCE_NATIVE, "shape", 0, "must be one of 1 (line), 2 (circle)"),
    (REFERENCE_NATIVE, "shape", 3, "must be one of 1 (line), 2 (circle)"),
    (REFERENCE_NATIVE, "radius", 0.0, POSITIVE), (REFERENCE_NATIVE, "radius", -1.0, POSITIVE),
    (REFERENCE_NATIVE, "radius", NAN, FINITE), (REFERENCE_NATIVE, "omega", INF, FINITE),
    (REFERENCE_NATIVE, "start[3]", NAN, FINITE), (REFERENCE_NATIVE, "velocity[1]", -INF, FINITE),
    (REFERENCE_NATIVE, "center[2]", NAN, FINITE),
]


def _set(inst, name, value):
    """Set `name` by its type; returns the call's status name."""
    if isinstance(value, int):
        return inst.status_of(inst.set_integer, [name], [value])
    return inst.status_of(inst.set, [name], [value])


def _get(inst, name, value):
    return inst.get_integer([name]) if isinstance(value, int) else list(inst.get([name]))


def _reason(message: str, name: str) -> tuple[str, str]:
    """("<[input ]name>", "<reason>") of a logged "<[input ]name> = <value> <reason>"
    (the value is printed by Python or C: left out)."""
    head, _, rest = message.partition(" = ")
    return head, rest.split(" ", 1)[1]


@pytest.mark.parametrize("native,name,value,reason", BAD)
def test_bad_value_is_refused_with_the_python_reason(models, native, name, value, reason):
    """fmi2Error, the old value kept, and the same logged reason as the
    pythonfmu twin's (the value itself printed by C or by Python)."""
    outcome = {}
    for fmu in (TWINS[native], native):
        inst = Driven(models / f"{fmu}.fmu")
        before = _get(inst, name, value)
        status = _set(inst, name, value)
        kept = _get(inst, name, value) == before
        [message] = [text for text in inst.errors() if f"{name} = " in text]
        outcome[fmu] = (status, kept, _reason(message, name))
        inst.close()
    head = f"input {name}" if name.split("[")[0] in ("nu", "w") else name
    assert outcome[native] == outcome[TWINS[native]] == ("error", True, (head, reason))


@pytest.mark.parametrize("native,name,value", [
    (ROBOT_NATIVE, "substeps", 1), (ROBOT_NATIVE, "substeps", 10000),
    (ROBOT_NATIVE, "integrator", 2), (ROBOT_NATIVE, "J2", 0.0), (ROBOT_NATIVE, "fv[1]", 0.0),
    (ROBOT_NATIVE, "q0[1]", -3.0), (ROBOT_NATIVE, "w_phase[1]", -7.0),
    (ROBOT_NATIVE, "nu_max", 0.0), (ROBOT_NATIVE, "noise_q[3]", 0.0),
    (ROBOT_NATIVE, "delay_steps", 0), (ROBOT_NATIVE, "delay_steps", 1000),
    (ROBOT_NATIVE, "noise_seed", -2147483648), (ROBOT_NATIVE, "noise_seed", 2147483647),
    (REFERENCE_NATIVE, "shape", 2), (REFERENCE_NATIVE, "radius", 1e-300),
    (REFERENCE_NATIVE, "omega", -2.0)])
def test_admissible_edge_values_are_accepted(models, native, name, value):
    for fmu in (TWINS[native], native):
        inst = Driven(models / f"{fmu}.fmu")
        assert _set(inst, name, value) == "ok", fmu
        assert _get(inst, name, value) == [value]
        inst.close()


@pytest.mark.parametrize("fmu", ["OmniRobot", ROBOT_NATIVE])
def test_q0_and_dq0_set_the_state_before_initialization(models, fmu):
    """q = q0, dq = dq0 from the set on (before fmi2ExitInitializationMode),
    in both twins; fmi2Reset returns the state to the start values (0)."""
    inst = Driven(models / f"{fmu}.fmu", "robot")
    inst.slave.setupExperiment(startTime=0.0)
    inst.set(["q0[1]", "q0[3]", "dq0[2]"], [0.4, -1.2, 0.25])
    outputs = [f"{v}[{i}]" for v in ("q", "dq") for i in (1, 2, 3)]
    assert list(inst.get(outputs)) == [0.4, 0.0, -1.2, 0.0, 0.25, 0.0]
    inst.slave.enterInitializationMode()
    inst.slave.exitInitializationMode()
    assert list(inst.get(outputs)) == [0.4, 0.0, -1.2, 0.0, 0.25, 0.0]
    inst.slave.reset()
    assert list(inst.get(outputs)) == [0.0] * 6
    inst.close()
