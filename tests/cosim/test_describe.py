"""describe_fmu and describe_ssp (what `mgsta-cosim info` prints) against
the files parsed independently with zipfile and ElementTree: the project's
FMUs and ClosedLoop.ssp, and a foreign FMU written here (Model Exchange
and co-simulation, declared types with units, Boolean/String/Enumeration,
binaries only for other platforms, no DefaultExperiment). Bad files give
one line and leave no temporary folder."""
import json
import os
import zipfile
from contextlib import nullcontext
from xml.etree import ElementTree as ET

import pytest

from mgsta_cosim.cosim import CoSimulationError
from mgsta_cosim.cosim.describe import describe, describe_fmu, describe_ssp

FMUS = ["OmniRobot", "MGSTAController", "Reference", "OmniRobotNative", "MGSTAControllerNative",
        "ReferenceNative"]
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}
TYPES = ("Real", "Integer", "Boolean", "String", "Enumeration")

FOREIGN = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Heater" guid="{11111111-2222-3333-4444-555555555555}"
    generationTool="SomeTool 9.1" description="a room heater" author="someone">
  <ModelExchange modelIdentifier="HeaterME" completedIntegratorStepNotNeeded="true"/>
  <CoSimulation modelIdentifier="HeaterCS" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUstate="true" maxOutputDerivativeOrder="1"
      canBeInstantiatedOnlyOncePerProcess="true"/>
  <UnitDefinitions>
    <Unit name="degC"><BaseUnit K="1" offset="273.15"/></Unit>
    <Unit name="W"><BaseUnit kg="1" m="2" s="-3"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Temperature"><Real unit="degC"/></SimpleType>
    <SimpleType name="Mode"><Enumeration><Item name="off" value="1"/><Item name="on" value="2"/>
    </Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="T" valueReference="1" causality="output" variability="continuous"
        initial="exact" description="room temperature"><Real declaredType="Temperature" start="20"/>
    </ScalarVariable>
    <ScalarVariable name="P" valueReference="2" causality="input"><Real unit="W" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="mode" valueReference="3" causality="parameter" variability="fixed">
      <Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="alarm" valueReference="4" causality="output" variability="discrete">
      <Boolean/></ScalarVariable>
    <ScalarVariable name="label" valueReference="5" causality="parameter" variability="fixed">
      <String start="kitchen"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/><Unknown index="4"/></Outputs>
    <InitialUnknowns><Unknown index="1"/><Unknown index="4"/></InitialUnknowns></ModelStructure>
</fmiModelDescription>
"""
FMI1 = ('<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" modelName="Gain" '
        'modelIdentifier="Gain" guid="{x}" numberOfContinuousStates="0" '
        'numberOfEventIndicators="0"><ModelVariables/><Implementation><CoSimulation_StandAlone>'
        '<Capabilities/></CoSimulation_StandAlone></Implementation></fmiModelDescription>')


def write_zip(path, entries):
    with zipfile.ZipFile(path, "w") as z:
        for name, data in entries:
            z.writestr(name, data)
    return path


def xml_root(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def xml_variables(root):
    """name -> (causality, variability, type, unit, start, description) as the XML says,
    with FMI 2.0's defaults (local, continuous) and a unit from the declared type."""
    declared = {t.get("name"): next(iter(t)) for t in root.iterfind("TypeDefinitions/SimpleType")}
    found = {}
    for var in root.iterfind("ModelVariables/ScalarVariable"):
        typed = next(e for e in var if e.tag in TYPES)
        unit = typed.get("unit") or declared.get(typed.get("declaredType"), typed).get("unit")
        kind = "Integer" if typed.tag == "Enumeration" else typed.tag
        found[var.get("name")] = (var.get("causality", "local"),
                                  var.get("variability", "continuous"), kind, unit,
                                  typed.get("start"), var.get("description"))
    return found


def described_variables(info):
    return {v["name"]: (v["causality"], v["variability"], v["type"], v["unit"], v["start"],
                        v["description"]) for v in info["variables"]}


@pytest.mark.parametrize("name", FMUS)
def test_a_project_fmu_is_described_as_its_model_description_says(models, name):
    fmu = models / f"{name}.fmu"
    root = xml_root(fmu)
    info = describe_fmu(fmu)
    assert described_variables(info) == xml_variables(root)
    assert [v["name"] for v in info["variables"]] == [
        v.get("name") for v in root.iterfind("ModelVariables/ScalarVariable")]
    assert [v["valueReference"] for v in info["variables"]] == [
        int(v.get("valueReference")) for v in root.iterfind("ModelVariables/ScalarVariable")]
    for key in ("fmiVersion", "modelName", "guid", "generationTool", "description"):
        assert info[key] == root.get(key)
    cs = root.find("CoSimulation")
    for flag in ("canHandleVariableCommunicationStepSize", "canGetAndSetFMUstate",
                 "canSerializeFMUstate", "needsExecutionTool",
                 "canBeInstantiatedOnlyOncePerProcess", "providesDirectionalDerivative"):
        assert info["coSimulation"][flag] is (cs.get(flag, "false") == "true"), flag
    assert info["modelExchange"] is None
    assert info["platforms"] == ["linux64"]
    assert info["sources"] is name.endswith("Native")
    experiment = root.find("DefaultExperiment")
    assert info["defaultExperiment"] == {
        "startTime": float(experiment.get("startTime")), "stopTime": float(experiment.get("stopTime")),
        "stepSize": float(experiment.get("stepSize")), "tolerance": None}
    assert info["units"] == {
        u.get("name"): {base: int(power) for base, power in u.find("BaseUnit").attrib.items()
                        if int(power)} for u in root.iterfind("UnitDefinitions/Unit")}
    json.dumps(info)  # JSON-able as it is


def test_a_foreign_fmu_for_other_platforms_is_described(tmp_path):
    fmu = write_zip(tmp_path / "Heater.fmu", [
        ("modelDescription.xml", FOREIGN), ("binaries/win64/HeaterCS.dll", b"MZ"),
        ("binaries/darwin64/HeaterCS.dylib", b"\xcf\xfa"), ("sources/heater.c", b"int x;")])
    info = describe(fmu)
    assert info["kind"] == "FMU"
    assert described_variables(info) == xml_variables(ET.fromstring(FOREIGN))
    assert described_variables(info)["T"][3] == "degC"  # from the declared type
    assert info["platforms"] == ["darwin64", "win64"] and info["sources"] is True
    assert info["modelExchange"]["modelIdentifier"] == "HeaterME"
    assert info["modelExchange"]["completedIntegratorStepNotNeeded"] is True
    cs = info["coSimulation"]
    assert (cs["modelIdentifier"], cs["canGetAndSetFMUstate"], cs["canSerializeFMUstate"],
            cs["canBeInstantiatedOnlyOncePerProcess"], cs["maxOutputDerivativeOrder"]) == (
        "HeaterCS", True, False, True, 1)
    assert info["defaultExperiment"] is None
    assert info["units"] == {"degC": {"K": 1, "offset": 273.15}, "W": {"kg": 1, "m": 2, "s": -3}}
    assert (info["generationTool"], info["author"]) == ("SomeTool 9.1", "someone")


def ssd_root(ssp):
    with zipfile.ZipFile(ssp) as z:
        return ET.fromstring(z.read("SystemStructure.ssd"))


def ssv_values(ssp):
    """set -> "component.variable" -> value text, from the .ssv files each
    .ssd binds: SystemStructure.ssd's set under its .ssv name, each variant
    <name>.ssd's under its name."""
    sets = {}
    with zipfile.ZipFile(ssp) as z:
        for ssd in (n for n in z.namelist() if n.endswith(".ssd")):
            for comp in ET.fromstring(z.read(ssd)).iterfind(".//ssd:Component", NS):
                for binding in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
                    ssv = ET.fromstring(z.read(binding.get("source")))
                    name = ssv.get("name") if ssd == "SystemStructure.ssd" else ssd[:-4]
                    for p in ssv.iterfind("ssv:Parameters/ssv:Parameter", NS):
                        typed = next(iter(p))
                        sets.setdefault(name, {})[
                            f"{comp.get('name')}.{p.get('name')}"] = typed.get("value")
    return sets


def test_an_ssp_is_described_as_its_files_say(models, private_tmp):
    ssp = models / "ClosedLoop.ssp"
    info = describe(ssp, components=True)
    root = ssd_root(ssp)
    assert info["kind"] == "SSP" and info["problems"] == [] and info["notes"] == []
    components = root.findall(".//ssd:Component", NS)
    assert [(c["name"], c["source"]) for c in info["components"]] == [
        (c.get("name"), c.get("source")) for c in components]
    assert [(c["from"], c["to"]) for c in info["connections"]] == [
        (f"{c.get('startElement')}.{c.get('startConnector')}",
         f"{c.get('endElement')}.{c.get('endConnector')}")
        for c in root.iterfind(".//ssd:Connection", NS)]
    expected = ssv_values(ssp)
    assert set(info["parameterSets"]) == set(expected) >= {"paper", "disturbed"}
    for name, values in expected.items():
        got = info["parameterSets"][name]
        assert set(got) == set(values)
        for var, text in values.items():
            assert got[var] == (float(text) if "." in text or "e" in text else int(text)), var
    experiment = root.find("ssd:DefaultExperiment", NS)
    assert info["defaultExperiment"] == {"startTime": float(experiment.get("startTime")),
                                         "stopTime": float(experiment.get("stopTime"))}
    with zipfile.ZipFile(ssp) as z:
        for comp in info["components"]:
            inner = private_tmp / "inner.fmu"
            inner.write_bytes(z.read(comp["source"]))
            assert described_variables(comp["fmu"]) == xml_variables(xml_root(inner))
            assert comp["guid"] == xml_root(inner).get("guid")
            inner.unlink()
    assert os.listdir(private_tmp) == []  # the unpacked SSP is gone
    assert "fmu" not in describe_ssp(ssp)["components"][0]  # only with components=True


def test_bad_fmus_are_one_line(tmp_path, models, private_tmp):
    good = ET.tostring(xml_root(models / "Reference.fmu"))
    cases = {
        "missing.fmu": (None, "file not found"),
        "text.fmu": (b"not a zip", "not a zip archive (or a truncated one)"),
        "empty.fmu": ([("binaries/linux64/x.so", b"x")], "no modelDescription.xml in the archive"),
        "xml.fmu": ([("modelDescription.xml", b"<fmiModelDescription")],
                    "invalid modelDescription.xml"),
        "twice.fmu": ([("modelDescription.xml", good), ("modelDescription.xml", good)],
                      "the archive holds modelDescription.xml more than once"),
        "fmi1.fmu": ([("modelDescription.xml", FMI1)],
                     "it is an FMI 1.0 FMU, only FMI 2.0 and 3.0 are described"),
    }
    for name, (content, reason) in cases.items():
        path = tmp_path / name
        if isinstance(content, bytes):
            path.write_bytes(content)
        elif content is not None:
            with pytest.warns(UserWarning) if name == "twice.fmu" else nullcontext():
                write_zip(path, content)
        with pytest.raises(CoSimulationError) as info:
            describe_fmu(path)
        message = str(info.value)
        assert "\n" not in message and message.startswith(f"{path}: {reason}"), message
    with pytest.raises(CoSimulationError) as info:
        describe_fmu(models / "Reference.fmu", limit=1000)
    assert "more than the limit of 1000 bytes" in str(info.value)
    assert os.listdir(private_tmp) == []


def test_hostile_ssps_are_one_line_or_a_problem_and_leave_no_folder(tmp_path, models, private_tmp):
    ssp = models / "ClosedLoop.ssp"
    with pytest.raises(CoSimulationError) as info:
        describe_ssp(ssp, limit=10_000)
    assert "more than the limit of 10000 bytes" in str(info.value)
    (tmp_path / "junk.ssp").write_bytes(b"PK\x03\x04" + bytes(100))
    with pytest.raises(CoSimulationError):
        describe_ssp(tmp_path / "junk.ssp")
    with zipfile.ZipFile(ssp) as z:
        entries = [(n, z.read(n)) for n in z.namelist()]
    ssd = dict(entries)["SystemStructure.ssd"].decode()
    outside = ssd.replace('source="resources/Reference.fmu"', 'source="../../Reference.fmu"')
    assert outside != ssd
    evil = write_zip(tmp_path / "evil.ssp", [(n, outside if n == "SystemStructure.ssd" else d)
                                             for n, d in entries])
    info = describe_ssp(evil)
    assert info["problems"] == ["reference: FMU source '../../Reference.fmu' is not a path inside "
                                "the SSP: refused"]
    assert [c["source"] for c in info["components"]] == [
        "resources/OmniRobot.fmu", "resources/MGSTAController.fmu", None]
    assert os.listdir(private_tmp) == []
