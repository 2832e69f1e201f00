"""`mgsta-cosim info FMU|SSP`: every variable with its causality, unit and
start as the modelDescription says (parsed here with zipfile and
ElementTree), the capabilities and the DefaultExperiment; an SSP's
parameter sets with the values of its .ssv files; --json; bad files one
line, exit 2, no temporary folder left."""
import json
import os
import subprocess
import sys
import tempfile
import zipfile
from xml.etree import ElementTree as ET

import pytest

FMUS = ["OmniRobot", "MGSTAController", "Reference", "OmniRobotNative", "MGSTAControllerNative",
        "ReferenceNative"]
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


@pytest.fixture
def info(cli, monkeypatch):
    """`info(*args, tmpdir=None)`: `mgsta-cosim info *args` in this process;
    `tmpdir`: the folder for its temporary files (tempfile's)."""
    def info(*args, tmpdir=None):
        with monkeypatch.context() as patch:
            if tmpdir:
                patch.setattr(tempfile, "tempdir", str(tmpdir))
            return cli("info", *args)
    return info


def md_root(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def table_rows(stdout: str) -> dict:
    """name -> its row's fields in the text's variable table (seven columns,
    the description last)."""
    lines = stdout.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("variables (")) + 2
    rows = {}
    for line in lines[start:]:
        if not line.startswith("  "):
            break
        fields = line.split(None, 6)
        rows[fields[0]] = fields
    return rows


@pytest.mark.parametrize("name", FMUS)
def test_info_lists_every_variable_as_the_model_description_says(info, models, name):
    fmu = models / f"{name}.fmu"
    done = info(fmu)
    assert done.returncode == 0, done.stderr
    rows = table_rows(done.stdout)
    variables = md_root(fmu).findall("ModelVariables/ScalarVariable")
    assert len(rows) == len(variables) and f"variables ({len(variables)}):" in done.stdout
    for var in variables:
        typed = next(iter(var))
        row = rows[var.get("name")]
        assert row[1] == var.get("causality")
        assert row[2] == var.get("variability", "continuous")
        assert row[3] == typed.tag
        assert row[4] == typed.get("unit", "-")
        assert row[5] == typed.get("start", "-")
        assert row[6] == var.get("description")


def test_info_shows_identity_capabilities_platforms_and_default_experiment(info, models):
    fmu = models / "MGSTAControllerNative.fmu"
    root = md_root(fmu)
    out = info(fmu).stdout.splitlines()
    for key in ("modelName", "guid", "generationTool", "description"):
        assert f"{key}: {root.get(key)}" in out
    capabilities = dict(line.split() for line in out if line.startswith("  can")
                        or line.startswith("  needs") or line.startswith("  provides"))
    for flag, value in root.find("CoSimulation").attrib.items():
        if flag != "modelIdentifier":
            assert capabilities[flag] == value, flag
    assert capabilities["providesDirectionalDerivative"] == "false"  # absent: FMI 2.0's default
    assert "binaries for: linux64; sources: yes" in out
    assert "default experiment: start 0 s, stop 10 s, step 0.001 s" in out
    assert "  V       kg m2 s-3 A-1" in out


def test_info_json_is_the_model_description(info, models):
    fmu = models / "OmniRobot.fmu"
    done = info(fmu, "--json")
    assert done.returncode == 0, done.stderr
    info = json.loads(done.stdout)
    variables = md_root(fmu).findall("ModelVariables/ScalarVariable")
    assert [(v["name"], v["causality"], v["unit"], v["start"]) for v in info["variables"]] == [
        (var.get("name"), var.get("causality"), next(iter(var)).get("unit"),
         next(iter(var)).get("start")) for var in variables]
    assert info["defaultExperiment"] == {"startTime": 0.0, "stopTime": 10.0, "stepSize": 0.001,
                                         "tolerance": None}
    assert info["kind"] == "FMU" and info["coSimulation"]["modelIdentifier"] == "OmniRobot"


def ssv_sets(ssp):
    """(SystemStructure.ssd's root, set -> [("component.variable", value
    text)]) from the .ssv files each .ssd binds: SystemStructure.ssd's set
    under its .ssv name, each variant <name>.ssd's under its name."""
    sets = {}
    with zipfile.ZipFile(ssp) as z:
        for file in (n for n in z.namelist() if n.endswith(".ssd")):
            root = ET.fromstring(z.read(file))
            for comp in root.iterfind(".//ssd:Component", NS):
                for binding in comp.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS):
                    ssv = ET.fromstring(z.read(binding.get("source")))
                    name = ssv.get("name") if file == "SystemStructure.ssd" else file[:-4]
                    for p in ssv.iterfind("ssv:Parameters/ssv:Parameter", NS):
                        sets.setdefault(name, []).append(
                            (f"{comp.get('name')}.{p.get('name')}", next(iter(p)).get("value")))
        ssd = ET.fromstring(z.read("SystemStructure.ssd"))
    return ssd, sets


@pytest.mark.parametrize("ssp", ["ClosedLoop.ssp", "ClosedLoopNative.ssp"])
def test_info_on_an_ssp_lists_components_connections_and_parameter_sets(info, models, tmp_path,
                                                                       ssp):
    done = info(models / ssp, tmpdir=tmp_path)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    ssd, sets = ssv_sets(models / ssp)
    for comp in ssd.iterfind(".//ssd:Component", NS):
        assert any(line.split()[:2] == [comp.get("name"), comp.get("source")] for line in lines)
    for c in ssd.iterfind(".//ssd:Connection", NS):
        link = (f"  {c.get('startElement')}.{c.get('startConnector')} -> "
                f"{c.get('endElement')}.{c.get('endConnector')}")
        assert link in lines
    assert set(sets) == {"paper", "disturbed", "matched", "matched-disturbed"}
    for name, values in sets.items():
        at = lines.index(f"  {name} ({len(values)} values):")
        shown = [line.split() for line in lines[at + 1:at + 1 + len(values)]]
        assert [row[0] for row in shown] == [var for var, _ in values]
        assert [float(row[1]) for row in shown] == [float(text) for _, text in values]
    assert "default experiment: start 0 s, stop 10 s" in lines
    assert os.listdir(tmp_path) == []  # the unpacked SSP was removed


def test_info_components_shows_each_components_variables(info, models):
    done = info(models / "ClosedLoop.ssp", "--components")
    assert done.returncode == 0, done.stderr
    for instance, fmu in (("robot", "OmniRobot"), ("controller", "MGSTAController"),
                          ("reference", "Reference")):
        section = done.stdout.split(f"component {instance}:\n", 1)[1]
        rows = table_rows(section)
        for var in md_root(models / f"{fmu}.fmu").findall("ModelVariables/ScalarVariable"):
            assert rows[var.get("name")][4] == next(iter(var)).get("unit", "-")


def one_error_line(done):
    assert done.returncode == 2 and "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), done.stderr
    return lines[0]


def test_bad_files_give_one_line_and_exit_2(info, tmp_path, models):
    private = tmp_path / "tmp"
    private.mkdir()
    assert "file not found" in one_error_line(info(tmp_path / "none.fmu", tmpdir=private))
    assert "file not found" in one_error_line(info(tmp_path / "none.ssp", tmpdir=private))
    (tmp_path / "text.fmu").write_text("not an FMU")
    assert one_error_line(info(tmp_path / "text.fmu")).endswith(
        "not a zip archive (or a truncated one)")
    (tmp_path / "text.ssp").write_text("not an SSP")
    assert "not an SSP archive (zip)" in one_error_line(info(tmp_path / "text.ssp"))
    with zipfile.ZipFile(tmp_path / "bare.fmu", "w") as z:
        z.writestr("binaries/linux64/bare.so", b"\x7fELF")
    assert one_error_line(info(tmp_path / "bare.fmu", tmpdir=private)).endswith(
        "no modelDescription.xml in the archive")
    line = one_error_line(info(models / "ClosedLoop.ssp", "--max-unpacked-size", "5000",
                              tmpdir=private))
    assert "more than the limit of 5000 bytes" in line
    assert "is not a positive whole number of bytes" in info(
        models / "Reference.fmu", "--max-unpacked-size", "-1").stderr
    assert os.listdir(private) == []


def test_a_hostile_ssp_is_described_with_its_problem_and_exit_2(info, tmp_path, models):
    with zipfile.ZipFile(models / "ClosedLoop.ssp") as z:
        entries = {n: z.read(n) for n in z.namelist()}
    ssd = entries["SystemStructure.ssd"].decode()
    entries["SystemStructure.ssd"] = ssd.replace('source="resources/OmniRobot.fmu"',
                                                 'source="/etc/passwd"').encode()
    with zipfile.ZipFile(tmp_path / "evil.ssp", "w") as z:
        for name, data in entries.items():
            z.writestr(name, data)
    private = tmp_path / "tmp"
    private.mkdir()
    done = info(tmp_path / "evil.ssp", tmpdir=private)
    line = one_error_line(done)
    assert line == (f"error: {tmp_path / 'evil.ssp'}: the master cannot run this system: robot: "
                    "FMU source '/etc/passwd' is not a path inside the SSP: refused")
    assert "problems (1):" in done.stdout and "root:" not in done.stdout
    assert os.listdir(private) == []


def test_a_reader_that_stops_early_gets_no_traceback(models):
    """`info ... | head`: the pipe closes before the description is written
    (a process of its own: its stdout is the pipe)."""
    done = subprocess.Popen([sys.executable, "-m", "mgsta_cosim.cli", "info",
                             str(models / "ClosedLoop.ssp"), "--components", "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    done.stdout.close()
    stderr = done.stderr.read()
    assert done.wait(timeout=300) == 0 and stderr == ""
