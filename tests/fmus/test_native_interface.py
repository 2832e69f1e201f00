"""MGSTAControllerNative.fmu has exactly MGSTAController.fmu's interface
(variables, start values, ModelStructure, parameter checks), is valid for
fmpy and needs no execution tool."""
import math
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from hosts.fmu_driver import Driven, interface, structure
from mgsta_cosim.fmus import NATIVE_FMUS
from mgsta_cosim.fmus.native_build import native_sources

PYTHON, NATIVE = "MGSTAController.fmu", "MGSTAControllerNative.fmu"


@pytest.fixture(scope="module")
def descriptions(models):
    return read_model_description(str(models / PYTHON)), read_model_description(str(models / NATIVE))


def test_same_variables_and_modelstructure(descriptions):
    py, native = descriptions
    assert len(native.modelVariables) == 50   # 45 + discretization, h, sample_steps, iterations[1], structure
    assert interface(native) == interface(py)
    assert structure(native.outputs) == structure(py.outputs)
    assert structure(native.initialUnknowns) == structure(py.initialUnknowns)
    feedthrough = dict(structure(native.outputs))
    assert feedthrough["nu[1]"] == [f"{v}[{i}]" for v in ("q", "dq", "qd", "dqd") for i in (1, 2, 3)]
    assert feedthrough["v[1]"] == []


def test_fmpy_validate_finds_no_problem(models):
    assert validate_fmu(str(models / NATIVE)) == []


def test_no_execution_tool_and_shipped_sources(models, descriptions):
    native = descriptions[1]
    cs = native.coSimulation
    assert (cs.modelIdentifier, cs.needsExecutionTool) == ("MGSTAControllerNative", False)
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    [sources] = native.buildConfigurations[0].sourceFileSets
    [spec] = [s for s in NATIVE_FMUS if s.name == "MGSTAControllerNative"]
    shipped = [p.name for p in native_sources(spec)]
    assert sources.sourceFiles == [n for n in shipped if n.endswith(".c")]
    assert {"mgsta_model.c", "mgsta_fmu.c", "fmi2_core.c"} <= set(sources.sourceFiles)
    names = zipfile.ZipFile(models / NATIVE).namelist()
    assert {f"sources/{n}" for n in shipped + ["model_variables.h"]} <= set(names)
    assert not [n for n in names if n.endswith(".py") or "pythonfmu" in n]


def test_start_values_read_back_equal(models, descriptions):
    """Every variable after initialization, inputs at their starts: the C
    table against the Python slave's own defaults."""
    names = [v.name for v in descriptions[0].modelVariables if v.type == "Real"]
    integers = [v.name for v in descriptions[0].modelVariables if v.type == "Integer"]
    assert integers == ["discretization", "sample_steps", "structure"]
    values = {}
    for fmu in (PYTHON, NATIVE):
        inst = Driven(models / fmu).initialize()
        values[fmu] = list(inst.get(names)) + inst.get_integer(integers)
        inst.close()
    assert values[NATIVE] == values[PYTHON]


BAD = [("k1", 0.0), ("k2", -1.0), ("alpha", math.nan), ("beta", math.inf), ("b", 0.0),
       ("kan", -0.013), ("ran", 0.0), ("ren", math.nan), ("L", 0.0), ("r", -0.042),
       ("p", 0.0), ("p", 0.5000001), ("p", math.nan), ("Theta[2]", 0.0), ("Mn[3]", -7.0),
       ("v0[1]", math.inf), ("q[1]", math.nan), ("dqd[3]", -math.inf)]


@pytest.mark.parametrize("name,value", BAD)
def test_bad_value_is_refused_like_python(models, name, value):
    """fmi2Error with a logged reason naming the variable, the old value kept."""
    outcome = {}
    for fmu in (PYTHON, NATIVE):
        inst = Driven(models / fmu)
        before = inst.get([name])
        status = inst.status_of(inst.set, [name], [value])
        outcome[fmu] = (status, list(inst.get([name])) == list(before),
                        any(name in text for text in inst.errors()))
        inst.close()
    assert outcome[NATIVE] == outcome[PYTHON] == ("error", True, True)


@pytest.mark.parametrize("name,value", [("p", 0.5), ("p", 1e-3), ("v0[2]", -3.0), ("k1", 1e-300)])
def test_admissible_edge_values_are_accepted(models, name, value):
    for fmu in (PYTHON, NATIVE):
        inst = Driven(models / fmu)
        assert inst.status_of(inst.set, [name], [value]) == "ok", fmu
        assert inst.get([name])[0] == value
        inst.close()
