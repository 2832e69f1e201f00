"""Per-component rates in SSP files (issue 23, item 4): write_ssp writes a
rate other than 1 as our annotation on the ssd:Component (read back here
with ElementTree, and valid against the SSP 1.0 schema), read_ssp reads it
into Component.rate and the run steps the component every n-th point (the
rows against the loop written out by hand); a bad annotation is one line
in System.problems, refused before anything runs; a variant of other rates
is left out; `info` shows the rates; libcosim and ecos run the file,
ignoring it (ecos: our Jacobi run at rate 1 bit for bit).

The system: int (Integrator) and g (Gain) in a loop, x' = k x, x(0) = 1."""
import os
import re
import warnings
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from c_fmus import built_fmus
from ecos_env import load_ecospy, variant_folder
from mgsta_cosim.cli import main
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, System, read_ssp,
                               simulate_system, write_ssp)
from mgsta_cosim.cosim.describe import describe_ssp
from mgsta_cosim.cosim.ssp import NS

H, K, N = 0.01, -0.5, 25
RATE_TYPE = "org.mgsta-cosim.rate"
SETS = {"base": {"int.x0": 1.0, "g.k": K}, "other": {"int.x0": 1.0, "g.k": K}}


def loop(g_rate=3, sets=SETS):
    fmus = built_fmus()
    return System("Loop", [Component("int", fmus["Integrator"]),
                           Component("g", fmus["Gain"], rate=g_rate)],
                  [Connection("int.x", "g.u"), Connection("g.y", "int.u")], sets,
                  stop_time=N * H)


@pytest.fixture
def ssp(tmp_path):
    return write_ssp(loop(), tmp_path / "Loop.ssp", step=H)


def quiet_read(path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        system = read_ssp(path)
    return system, [str(w.message) for w in caught]


def rates_in(ssd_text: bytes) -> dict:
    """component -> the `every` of each rate annotation on it, as written."""
    root = ET.fromstring(ssd_text)
    return {c.get("name"): [a.find("{urn:mgsta-cosim:ssp:annotations}Rate").get("every")
                            for a in c.findall("ssd:Annotations/ssc:Annotation", NS)
                            if a.get("type") == RATE_TYPE]
            for c in root.iterfind(".//ssd:Component", NS)}


def by_hand(n_steps, rate):
    """Gauss-Seidel written out: int steps by Euler at every point; g reads x
    and gives y = k x at its points only (k a multiple of its rate, or the
    last), y held in between."""
    x, y = 1.0, K
    xs = [x]
    for k in range(1, n_steps + 1):
        x = x + H * y
        if k % rate == 0 or k == n_steps:
            y = K * x
        xs.append(x)
    return np.array(xs)


def test_a_rate_is_written_on_its_component_in_every_ssd(ssp):
    with zipfile.ZipFile(ssp) as z:
        for ssd in ("SystemStructure.ssd", "other.ssd"):
            assert rates_in(z.read(ssd)) == {"int": [], "g": ["3"]}
    system, lines = quiet_read(ssp)
    assert lines == [] and system.problems == []
    assert [(c.name, c.rate) for c in system.components] == [("int", 1), ("g", 3)]


def test_a_rate_of_1_writes_no_annotation(tmp_path):
    path = write_ssp(loop(g_rate=1), tmp_path / "Loop.ssp", step=H)
    with zipfile.ZipFile(path) as z:
        text = z.read("SystemStructure.ssd")
    assert rates_in(text) == {"int": [], "g": []}
    assert ET.fromstring(text).find(".//ssd:Component/ssd:Annotations", NS) is None
    assert b"mgsta-cosim" not in text


@pytest.mark.parametrize("rate", [0, -1, 2.5, True, "3"])
def test_a_bad_rate_is_not_written(tmp_path, rate):
    with pytest.raises(CoSimulationError, match=re.escape(
            f"Loop: the rate of g must be a whole number >= 1, got {rate!r}")):
        write_ssp(loop(g_rate=rate), tmp_path / "Loop.ssp", step=H)
    assert not (tmp_path / "Loop.ssp").exists()


def test_the_file_is_valid_ssp_1_0(ssp, tmp_path):
    import fmpy.ssp
    from lxml import etree  # a test dependency (pyproject.toml)
    schema = etree.XMLSchema(file=os.path.join(os.path.dirname(fmpy.ssp.__file__), "schema",
                                               "SystemStructureDescription.xsd"))
    with zipfile.ZipFile(ssp) as z:
        for ssd in ("SystemStructure.ssd", "other.ssd"):
            document = etree.fromstring(z.read(ssd))
            assert schema.validate(document), schema.error_log
            assert document.find(".//{urn:mgsta-cosim:ssp:annotations}Rate") is not None


@pytest.mark.parametrize("rate", [3, 5, N, 100, np.int64(4)])
def test_the_run_steps_it_at_its_points(tmp_path, rate):
    path = write_ssp(loop(g_rate=rate), tmp_path / "Loop.ssp", step=H)
    for loop_kind in ("python", "compiled"):
        rows = simulate_system(path, step=H, loop=loop_kind)
        assert np.array_equal(rows["int.x"], by_hand(N, rate)), loop_kind


def edited(ssp, tmp_path, old, new):
    """A copy of `ssp` with `old` replaced by `new` in SystemStructure.ssd,
    without the variant."""
    target = tmp_path / "edited.ssp"
    with zipfile.ZipFile(ssp) as z, zipfile.ZipFile(target, "w") as out:
        for name in z.namelist():
            if name == "other.ssd":
                continue
            data = z.read(name)
            if name == "SystemStructure.ssd":
                text = data.decode()
                assert old in text
                data = text.replace(old, new).encode()
            out.writestr(name, data)
    return target


RATE = '<mc:Rate every="3" />'
BAD = [
    (RATE, '<mc:Rate every="0" />', "edited.ssp: g: rate every='0' is not a whole number >= 1"),
    (RATE, '<mc:Rate every="-2" />', "rate every='-2' is not a whole number >= 1"),
    (RATE, '<mc:Rate every="1.5" />', "rate every='1.5' is not a whole number >= 1"),
    (RATE, '<mc:Rate every="ten" />', "rate every='ten' is not a whole number >= 1"),
    (RATE, '<mc:Rate every="99999999999" />', "rate every='99999999999' is not a whole"),
    (RATE, '<mc:Rate />', "rate every='None' is not a whole number >= 1"),
    (RATE, '<mc:Other every="3" />', "an annotation(s) of type org.mgsta-cosim.rate need(s) "
                                     "to be one holding one mc:Rate"),
    (f"{RATE}\n", f"{RATE}</ssc:Annotation><ssc:Annotation type=\"{RATE_TYPE}\">{RATE}",
     "several annotation(s) of type org.mgsta-cosim.rate"),
]


@pytest.mark.parametrize("old, new, line", BAD)
def test_a_bad_rate_is_one_line_refused_before_the_run(ssp, tmp_path, old, new, line):
    path = edited(ssp, tmp_path, old, new)
    system, _ = quiet_read(path)
    assert len(system.problems) == 1 and line in system.problems[0]
    assert "\n" not in system.problems[0]
    assert [c.rate for c in system.components] == [1, 1]
    with pytest.raises(CoSimulationError, match=re.escape(line)) as caught:
        simulate_system(path, step=H)
    assert caught.value.result is None or len(caught.value.result) == 0


def test_other_tools_annotations_on_a_component_are_ignored(ssp, tmp_path):
    path = edited(ssp, tmp_path, f'type="{RATE_TYPE}"', 'type="com.example.other"')
    system, lines = quiet_read(path)
    assert system.problems == [] and lines == []
    assert [c.rate for c in system.components] == [1, 1]


def test_a_variant_of_other_rates_is_left_out(ssp, tmp_path):
    target = tmp_path / "variant.ssp"
    with zipfile.ZipFile(ssp) as z, zipfile.ZipFile(target, "w") as out:
        for name in z.namelist():
            data = z.read(name)
            if name == "other.ssd":
                data = data.replace(b'every="3"', b'every="4"')
            out.writestr(name, data)
    system, lines = quiet_read(target)
    assert list(system.parameter_sets) == ["base"]
    assert lines == ["variant.ssp: variant other.ssd has other component rates than "
                     "SystemStructure.ssd (not supported): left out"]


def test_info_shows_the_rates(ssp, tmp_path, capsys):
    info = describe_ssp(ssp)
    assert [(c["name"], c["rate"]) for c in info["components"]] == [("int", 1), ("g", 3)]
    assert main(["info", str(ssp)]) == 0
    lines = capsys.readouterr().out.splitlines()
    start = lines.index("components (2):")
    assert lines[start + 1].split() == ["name", "rate", "source", "model", "GUID"]
    assert [line.split()[:2] for line in lines[start + 2:start + 4]] == [["int", "1"],
                                                                          ["g", "3"]]
    plain = write_ssp(loop(g_rate=1), tmp_path / "Plain.ssp", step=H)
    assert main(["info", str(plain)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[lines.index("components (2):") + 1].split() == ["name", "source", "model",
                                                                "GUID"]


@pytest.mark.slow
def test_libcosim_runs_it_ignoring_the_rate(ssp, tmp_path):
    pytest.importorskip("libcosimpy")
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.ERROR)
    folder = tmp_path / "unpacked"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    execution = CosimExecution.from_ssp_file(str(Path(folder) / "SystemStructure.ssd"))
    assert execution.num_slaves() == 2
    for _ in range(N):
        assert execution.step()
    assert execution.status().current_time == round(N * H * 1e9)


@pytest.mark.slow
def test_ecos_runs_it_ignoring_the_rate(ssp, tmp_path):
    try:
        ecospy = load_ecospy()
    except (ImportError, OSError) as exc:
        pytest.skip(f"the ecos engine cannot load: {exc}")
    ours = simulate_system(write_ssp(loop(g_rate=1), tmp_path / "Plain.ssp", step=H), step=H,
                           algorithm="jacobi", clock="summed", parameter_set="base")
    ecospy.EcosLib.set_log_level("warn")
    sim = ecospy.EcosSimulation(ssp_path=str(variant_folder(ssp, "paper", tmp_path / "v")),
                                step_size=H)
    try:
        assert sim.init(parameter_set="base")
        rows = [[sim.get_real("int::x"), sim.get_real("g::y")]]
        for _ in range(N):
            sim.step()
            rows.append([sim.get_real("int::x"), sim.get_real("g::y")])
        sim.terminate()
    finally:
        sim.free()
    assert np.array_equal(np.array(rows), np.column_stack([ours["int.x"], ours["g.y"]]))
