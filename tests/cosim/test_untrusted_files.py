"""Files that are not what they claim and untrusted archives (issue #9,
items 6-8): one line and exit 2 from every entry point, no temporary folder
left behind, sources contained in the SSP, a plain C modelIdentifier, only
the files the system uses unpacked, and a limit on the unpacked size."""
import os
import shutil
import subprocess
import sys
import tempfile
import warnings
import zipfile

import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, System, read_ssp,
                               simulate, simulate_system, write_ssp)
from mgsta_cosim.cosim.instance import read_description

SO = "binaries/linux64/Gain.so"


def cli(*args):
    """`mgsta-cosim *args` in a fresh empty folder (a default output such as
    simulate's out/ lands there, not in the repository)."""
    with tempfile.TemporaryDirectory() as cwd:
        return subprocess.run([sys.executable, "-m", "mgsta_cosim.cli", *map(str, args)],
                              capture_output=True, text=True, timeout=300, cwd=cwd)


def gain_entries():
    with zipfile.ZipFile(built_fmus()["Gain"]) as z:
        return {name: z.read(name) for name in z.namelist()}


def archive(path, entries):
    """Write the zip `path` with the (name, bytes) pairs `entries` (duplicates allowed)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zipfile warns about a duplicate name
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
            for name, data in entries:
                z.writestr(name, data)
    return path


def with_description(md: str, binary=True):
    """Entries of Gain.fmu with modelDescription.xml replaced by `md`."""
    entries = [("modelDescription.xml", md.encode())]
    return entries + ([(SO, gain_entries()[SO])] if binary else [])


FMI1 = ('<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" modelName="Gain" '
        'modelIdentifier="Gain" guid="{x}" numberOfContinuousStates="0" '
        'numberOfEventIndicators="0"><ModelVariables/><Implementation><CoSimulation_StandAlone>'
        '<Capabilities/></CoSimulation_StandAlone></Implementation></fmiModelDescription>')
FMI3 = ('<?xml version="1.0"?><fmiModelDescription fmiVersion="3.0" modelName="Gain" '
        'instantiationToken="{x}"><CoSimulation modelIdentifier="Gain"/><ModelVariables>'
        '<Float64 name="time" valueReference="0" causality="independent"/>'
        '<Float64 name="y" valueReference="1" causality="output"/></ModelVariables>'
        '<ModelStructure><Output valueReference="1"/></ModelStructure></fmiModelDescription>')


def hostile_fmus(folder):
    """name -> (path of a hostile variant of Gain.fmu, the reason expected in its line)."""
    good = gain_entries()
    md = good["modelDescription.xml"].decode()
    so = good[SO]
    made = {}

    def add(name, entries, reason):
        made[name] = (archive(folder / f"hostile{len(made)}.fmu", entries), reason)

    (folder / "text.fmu").write_text("not a zip at all")
    made["not a zip"] = (folder / "text.fmu", "not a zip archive (or a truncated one)")
    whole = archive(folder / "whole.fmu", good.items()).read_bytes()
    (folder / "truncated.fmu").write_bytes(whole[:len(whole) * 2 // 3])
    made["truncated"] = (folder / "truncated.fmu", "not a zip archive (or a truncated one)")
    damaged = bytearray(whole)
    start = whole.index(b"PK\x03\x04", 4) + 200  # inside the second entry's (the binary's) data
    damaged[start:start + 64] = bytes(64)
    (folder / "damaged.fmu").write_bytes(bytes(damaged))
    made["damaged"] = (folder / "damaged.fmu", "a damaged zip archive")
    add("not xml", with_description("<fmiModelDescription fmiVersion="), "invalid modelDescription.xml")
    add("schema", with_description(md.replace('modelName="Gain"', 'modelName="Gain" bogus="1"')),
        "invalid modelDescription.xml: ERROR")
    add("twice", with_description(md) + [("modelDescription.xml", md.encode())],
        "the archive holds modelDescription.xml more than once")
    add("no description", [(SO, so)], "no modelDescription.xml in the archive")
    add("fmi1", with_description(FMI1), "it is an FMI 1.0 FMU, only FMI 2.0 and 3.0 are supported")
    add("fmi3 in linux64", with_description(FMI3),
        "no binary for x86_64-linux (binaries/x86_64-linux/Gain.so); it has binaries for: linux64")
    me = md.replace("<CoSimulation ", "<ModelExchange ").replace(
        ' canHandleVariableCommunicationStepSize="true"', "")
    add("model exchange", with_description(me),
        "it is a Model Exchange FMU, the master needs co-simulation")
    add("no binary", with_description(md, binary=False) + [("binaries/win64/Gain.dll", b"MZ")],
        "no binary for linux64 (binaries/linux64/Gain.so); it has binaries for: win64")
    add("foreign binary", with_description(md, binary=False) + [(SO, b"MZ\x90\x00" * 64)],
        "its binary cannot be loaded (")
    add("stopTime abc", with_description(md.replace(
        "<ModelVariables>", '<DefaultExperiment stopTime="abc"/><ModelVariables>')),
        "invalid modelDescription.xml: ERROR")
    for evil in ("/tmp/evil", "../../evil", "Gain;rm", ""):
        add(f"modelIdentifier {evil!r}", with_description(md.replace(
            'modelIdentifier="Gain"', f'modelIdentifier="{evil}"')),
            f"modelIdentifier '{evil}' is not a plain C identifier")
    return made


@pytest.fixture(scope="module")
def hostile(tmp_path_factory):
    return hostile_fmus(tmp_path_factory.mktemp("hostile"))


CASES = ["not a zip", "truncated", "damaged", "not xml", "schema", "twice", "no description",
         "fmi1", "fmi3 in linux64", "model exchange", "no binary", "foreign binary", "stopTime abc",
         "modelIdentifier '/tmp/evil'", "modelIdentifier '../../evil'",
         "modelIdentifier 'Gain;rm'", "modelIdentifier ''"]


@pytest.mark.parametrize("case", CASES)
def test_a_bad_fmu_is_one_line_and_leaves_no_temporary_folder(hostile, private_tmp, case):
    fmu, reason = hostile[case]
    cwd = os.getcwd()
    with pytest.raises(CoSimulationError) as info:
        simulate([Component("g", fmu)], [], 1.0, 0.5)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"g: cannot load {fmu.name}: {reason}")
    assert os.listdir(private_tmp) == []  # the failed load left nothing behind
    assert os.getcwd() == cwd  # fmpy's failed library load changes it; the master restores it


def ssp_with(tmp_path, fmu, name="Bad.ssp"):
    """An SSP archive of a good Integrator and `fmu` as component g (resources/Gain.fmu),
    linked both ways."""
    good = write_ssp(System("Loop", [Component("int", built_fmus()["Integrator"]),
                                     Component("g", built_fmus()["Gain"])],
                            [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                            stop_time=1.0), tmp_path / "good.ssp")
    with zipfile.ZipFile(good) as z:
        entries = [(n, z.read(n)) for n in z.namelist() if n != "resources/Gain.fmu"]
    return archive(tmp_path / name, entries + [("resources/Gain.fmu", fmu.read_bytes())])


@pytest.mark.parametrize("case", ["not a zip", "truncated", "fmi3 in linux64", "no binary", "foreign binary",
                                  "modelIdentifier '/tmp/evil'"])
@pytest.mark.slow
def test_simulate_gives_one_line_and_exit_2_for_a_bad_fmu_in_the_ssp(hostile, tmp_path, case):
    fmu, reason = hostile[case]
    out = tmp_path / "out.csv"
    done = cli("simulate", ssp_with(tmp_path, fmu), "--out", out)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: g: cannot load Gain.fmu: {reason}")
    assert not out.exists()


def test_the_ssp_reader_checks_connectors_without_a_traceback(hostile, tmp_path):
    """read_ssp notes a bad FMU as a problem (the connector check cannot read it)."""
    system = read_ssp(ssp_with(tmp_path, hostile["schema"][0]))
    try:
        assert [p for p in system.problems if p.startswith("g:")] == [
            p for p in system.problems if "cannot load Gain.fmu: invalid modelDescription.xml" in p]
        assert len(system.problems) == 1 and system.components[1].fmu is None
    finally:
        system.unpacked.cleanup()


def test_a_failed_ssp_load_leaves_no_temporary_folder(hostile, tmp_path, private_tmp):
    for case in ("truncated", "no binary", "foreign binary"):
        with pytest.raises(CoSimulationError):
            simulate_system(ssp_with(tmp_path, hostile[case][0]), 1.0, 0.5)
    (tmp_path / "junk.ssp").write_bytes(b"PK\x03\x04" + bytes(100))
    with pytest.raises(CoSimulationError):
        simulate_system(tmp_path / "junk.ssp", 1.0, 0.5)
    assert os.listdir(private_tmp) == []


def test_a_damaged_ssp_archive_is_one_line(tmp_path, private_tmp):
    ssp = ssp_with(tmp_path, built_fmus()["Gain"]).read_bytes()
    damaged = bytearray(ssp)
    start = ssp.index(b"SystemStructure.ssd") + 60  # inside the .ssd's compressed data
    damaged[start:start + 32] = bytes(32)
    (tmp_path / "damaged.ssp").write_bytes(bytes(damaged))
    with pytest.raises(CoSimulationError) as info:
        read_ssp(tmp_path / "damaged.ssp")
    assert str(info.value).startswith("damaged.ssp: a damaged zip archive (")
    assert "\n" not in str(info.value) and os.listdir(private_tmp) == []


@pytest.mark.parametrize("second", ["SystemStructure.ssd", "./SystemStructure.ssd"])
def test_an_ssp_archive_with_an_entry_twice_is_refused(tmp_path, private_tmp, second):
    ssp = ssp_with(tmp_path, built_fmus()["Gain"])
    with zipfile.ZipFile(ssp) as z:
        entries = [(n, z.read(n)) for n in z.namelist()]
    twice = archive(tmp_path / "twice.ssp", entries + [(second, b"<other/>")])
    with pytest.raises(CoSimulationError) as info:
        read_ssp(twice)
    assert str(info.value) == "twice.ssp: the archive holds SystemStructure.ssd more than once"
    assert os.listdir(private_tmp) == []


@pytest.mark.slow
def test_default_experiment_that_is_not_a_number(tmp_path):
    ssp = ssp_with(tmp_path, built_fmus()["Gain"])
    with zipfile.ZipFile(ssp) as z:
        entries = [(n, z.read(n)) for n in z.namelist()]
    ssd = dict(entries)["SystemStructure.ssd"].decode()
    bad = ssd.replace('stopTime="1.0"', 'stopTime="abc"')
    assert bad != ssd
    edited = archive(tmp_path / "abc.ssp", [(n, bad.encode() if n == "SystemStructure.ssd" else d)
                                            for n, d in entries])
    done = cli("simulate", edited)
    assert done.returncode == 2
    assert done.stderr.splitlines() == ["error: abc.ssp: DefaultExperiment stopTime 'abc' is not "
                                        "a number"]


@pytest.mark.slow
def test_connection_to_a_system_connector_names_the_system(tmp_path):
    ssp = ssp_with(tmp_path, built_fmus()["Gain"])
    with zipfile.ZipFile(ssp) as z:
        entries = [(n, z.read(n)) for n in z.namelist()]
    ssd = dict(entries)["SystemStructure.ssd"].decode()
    link = '<ssd:Connection startElement="int" startConnector="x" endElement="g" endConnector="u" />'
    assert link in ssd
    bad = ssd.replace(link, '<ssd:Connection startConnector="drive" endElement="g" '
                            'endConnector="u" />')
    edited = archive(tmp_path / "sys.ssp", [(n, bad.encode() if n == "SystemStructure.ssd" else d)
                                            for n, d in entries])
    done = cli("simulate", edited)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        "error: sys.ssp: connection Loop.drive -> g.u uses the connectors of the system Loop "
        "itself; drive unconnected inputs with an input table instead"]


# --- containment -----------------------------------------------------------------------------

@pytest.fixture
def unpacked(tmp_path):
    """An unpacked SSP folder (int, g) next to an outside folder holding a real FMU and .ssv."""
    fmus = built_fmus()
    ssp = write_ssp(System("Loop", [Component("int", fmus["Integrator"]),
                                    Component("g", fmus["Gain"])],
                           [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                           {"base": {"g.k": -0.5}}, stop_time=1.0), tmp_path / "Loop.ssp")
    folder = tmp_path / "ssp"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    outside = tmp_path / "outside"
    outside.mkdir()
    shutil.copy(fmus["Gain"], outside / "Gain.fmu")
    shutil.copy(folder / "resources/base/g.ssv", outside / "g.ssv")
    return folder


def edit(folder, old, new):
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text()
    assert old in text
    ssd.write_text(text.replace(old, new))


def fmu_refusal(folder, source):
    edit(folder, 'source="resources/Gain.fmu"', f'source="{source}"')
    try:
        with pytest.raises(CoSimulationError) as info:
            simulate_system(folder, 1.0, 0.5)
        return str(info.value)
    finally:
        edit(folder, f'source="{source}"', 'source="resources/Gain.fmu"')


@pytest.mark.parametrize("existing,missing", [
    ("../outside/Gain.fmu", "../outside/Nope.fmu"),
    ("resources/../../outside/Gain.fmu", "resources/../../outside/Nope.fmu"),
    ("{outside}/Gain.fmu", "{outside}/Nope.fmu"),
    ("file://{outside}/Gain.fmu", "file://{outside}/Nope.fmu"),
])
def test_an_fmu_source_outside_the_ssp_is_refused_alike_whether_it_exists(unpacked, existing,
                                                                         missing):
    outside = unpacked.parent / "outside"
    existing, missing = existing.format(outside=outside), missing.format(outside=outside)
    assert (outside / "Gain.fmu").is_file() and not (outside / "Nope.fmu").exists()
    found, absent = fmu_refusal(unpacked, existing), fmu_refusal(unpacked, missing)
    assert found == f"g: FMU source '{existing}' is not a path inside the SSP: refused"
    assert absent == found.replace(existing, missing)  # the same line: nothing about existence


def test_a_symbolic_link_out_of_the_ssp_folder_is_refused(unpacked):
    (unpacked / "resources/Gain.fmu").unlink()
    (unpacked / "resources/Gain.fmu").symlink_to(unpacked.parent / "outside/Gain.fmu")
    with pytest.raises(CoSimulationError) as info:
        simulate_system(unpacked, 1.0, 0.5)
    assert str(info.value) == ("g: FMU source 'resources/Gain.fmu' is not a path inside the SSP: "
                               "refused")


@pytest.mark.parametrize("source", ["../outside/g.ssv", "../outside/none.ssv", "/etc/hostname",
                                    "/nonexistent/x.ssv"])
def test_a_parameter_binding_outside_the_ssp_is_refused(unpacked, source):
    edit(unpacked, 'source="resources/base/g.ssv"', f'source="{source}"')
    with pytest.raises(CoSimulationError) as info:
        read_ssp(unpacked)
    assert str(info.value) == (f"ssp: g: parameter file '{source}' is not a path inside the SSP: "
                               f"refused")


def test_an_archive_entry_that_climbs_out_is_never_written(tmp_path, private_tmp):
    ssp = ssp_with(tmp_path, built_fmus()["Gain"])
    with zipfile.ZipFile(ssp) as z:
        entries = [(n, z.read(n)) for n in z.namelist()]
    evil = archive(tmp_path / "evil.ssp", entries + [("../../escaped.txt", b"x"),
                                                     ("/abs_escaped.txt", b"x")])
    system = read_ssp(evil)
    system.unpacked.cleanup()
    assert not any(p.name.endswith("escaped.txt") for p in tmp_path.rglob("*"))


# --- extraction limits -------------------------------------------------------------------------

def padded_ssp(tmp_path, unused_size):
    """The loop's SSP plus entries it does not use: an FMU, an .ssv and `unused_size` zeros."""
    ssp = ssp_with(tmp_path, built_fmus()["Gain"])
    with zipfile.ZipFile(ssp) as z:
        entries = [(n, z.read(n)) for n in z.namelist()]
    extra = [("resources/Unused.fmu", built_fmus()["Logic"].read_bytes()),
             ("resources/other/g.ssv", dict(entries).get("resources/base/g.ssv", b"<x/>")),
             ("big/zeros.bin", bytes(unused_size))]
    return archive(tmp_path / "padded.ssp", entries + extra)


def test_only_the_files_the_system_uses_are_unpacked(tmp_path, private_tmp):
    ssp = padded_ssp(tmp_path, 10**6)
    with zipfile.ZipFile(ssp) as z:
        used = {"SystemStructure.ssd", "resources/Integrator.fmu", "resources/Gain.fmu"}
        assert used < set(z.namelist())
    system = read_ssp(ssp)
    try:
        root = system.unpacked.name
        written = {os.path.relpath(os.path.join(d, f), root)
                   for d, _, files in os.walk(root) for f in files}
        assert written == used
    finally:
        system.unpacked.cleanup()


@pytest.mark.slow
def test_an_archive_over_the_size_limit_is_refused(tmp_path, private_tmp):
    size = 8 * 2**20  # 8 MiB of zeros: some 8 kB compressed
    ssp = padded_ssp(tmp_path, size)
    assert ssp.stat().st_size < 2**20
    with zipfile.ZipFile(ssp) as z:
        declared = sum(i.file_size for i in z.infolist())
    limit = 2**20
    with pytest.raises(CoSimulationError) as info:
        simulate_system(ssp, 1.0, 0.5, max_unpacked_size=limit)
    assert str(info.value) == (f"padded.ssp: the archive would unpack to {declared} bytes, more "
                               f"than the limit of {limit} bytes")
    assert os.listdir(private_tmp) == []
    done = cli("simulate", ssp, "--max-unpacked-size", limit, "--out", tmp_path / "o.csv")
    assert done.returncode == 2
    assert done.stderr.splitlines() == [f"error: {info.value}"]
    done = cli("simulate", ssp, "--max-unpacked-size", declared, "--out", tmp_path / "o.csv")
    assert done.returncode == 0, done.stderr  # at the limit: runs
    done = cli("simulate", ssp, "--max-unpacked-size", "lots")
    assert done.returncode == 2 and "is not a positive whole number of bytes" in done.stderr


def test_an_fmu_over_the_size_limit_is_refused(tmp_path):
    entries = list(gain_entries().items()) + [("resources/zeros.bin", bytes(2**20))]
    fmu = archive(tmp_path / "Big.fmu", entries)
    with pytest.raises(CoSimulationError) as info:
        read_description(fmu, limit=2**19)
    assert "more than the limit of 524288 bytes" in str(info.value)
