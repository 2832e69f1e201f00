"""Parameter sets as SSP 1.0 variants (issue #22, item 3): write_ssp writes
SystemStructure.ssd with the first set and one <set>.ssd per further set,
each binding one set (SSP 1.0 applies every binding of an .ssd); the reader
names a variant by its file; an archive of the older kind (one .ssd binding
several named sets to a component) is read as named alternatives, with a
warning; a variant of another structure is left out, with a warning.

The system: int (Integrator) and g (Gain) in a loop, x_k = (1 + k h)^k x0."""
import shutil
import warnings
import zipfile

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cli import main
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, System, read_ssp,
                               simulate_system, write_ssp)
from mgsta_cosim.cosim.ssp import NS

H = 0.1
SETS = {"base": {"int.x0": 1.0, "g.k": -0.5}, "tuned": {"int.x0": 2.0, "g.k": -1.0},
        "half": {"int.x0": 0.5}}


def loop(sets=SETS):
    fmus = built_fmus()
    return System("Loop", [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"])],
                  [Connection("int.x", "g.u"), Connection("g.y", "int.u")], sets, stop_time=1.0)


@pytest.fixture
def ssp(tmp_path):
    return write_ssp(loop(), tmp_path / "Loop.ssp", step=H)


def quiet_read(path):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        system = read_ssp(path)
    return system, [str(w.message) for w in caught]


def test_each_set_is_a_variant_binding_it_alone(ssp):
    with zipfile.ZipFile(ssp) as z:
        assert [n for n in z.namelist() if n.endswith(".ssd")] == [   # sorted: archive.write_zip
            "SystemStructure.ssd", "half.ssd", "tuned.ssd"]
        for ssd, name in (("SystemStructure.ssd", "base"), ("tuned.ssd", "tuned"),
                          ("half.ssd", "half")):
            text = z.read(ssd).decode()
            assert text.count("<ssd:ParameterBinding ") == (1 if name == "half" else 2)
            assert f"resources/{name}/int.ssv" in text
            assert '<osp:FixedStepAlgorithm baseStepSize="0.1" />' in text
    system, lines = quiet_read(ssp)
    assert lines == [] and system.parameter_sets == SETS


@pytest.mark.filterwarnings("ignore:g. its parameter bindings are not applied")
@pytest.mark.parametrize("name", ["base", "tuned", "half"])
def test_a_variant_runs_its_values(ssp, name):
    x = simulate_system(ssp, 1.0, H, parameter_set=name)["int.x"]
    k = SETS[name].get("g.k", 1.0)  # half binds int alone: g keeps its default k = 1
    assert np.allclose(x, SETS[name]["int.x0"] * (1 + k * H) ** np.arange(11), rtol=1e-14)


def test_an_unknown_variant_is_one_line(ssp):
    with pytest.raises(CoSimulationError, match=r"^Loop: no parameter set 'other' \(the system "
                                                r"has: base, half, tuned\)$"):
        simulate_system(ssp, 1.0, H, parameter_set="other")


def test_a_variant_of_another_structure_is_left_out(ssp, tmp_path):
    folder = tmp_path / "unpacked"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    tuned = folder / "tuned.ssd"
    tuned.write_text(tuned.read_text().replace('endConnector="u"', 'endConnector="x0"', 1))
    system, lines = quiet_read(folder)
    assert list(system.parameter_sets) == ["base", "half"]
    assert lines == ["unpacked: variant tuned.ssd has other components or connections than "
                     "SystemStructure.ssd (not supported): left out"]


def test_an_archive_of_the_older_kind_is_read_as_named_alternatives(ssp, tmp_path):
    """All sets bound in SystemStructure.ssd, as mgsta-cosim wrote before."""
    folder = tmp_path / "Old"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text()
    for name in ("tuned", "half"):
        (folder / f"{name}.ssd").unlink()
        binding = '<ssd:ParameterBinding source="resources/base/int.ssv" />'
        text = text.replace(binding, binding + f'<ssd:ParameterBinding source="resources/{name}'
                                               f'/int.ssv" />', 1)
    text = text.replace('<ssd:ParameterBinding source="resources/base/g.ssv" />',
                        '<ssd:ParameterBinding source="resources/base/g.ssv" />'
                        '<ssd:ParameterBinding source="resources/tuned/g.ssv" />', 1)
    ssd.write_text(text)
    system, lines = quiet_read(folder)
    assert system.parameter_sets == {"base": SETS["base"], "tuned": SETS["tuned"],
                                     "half": SETS["half"]}
    assert lines == ["Old: SystemStructure.ssd binds several named parameter sets (base, half, "
                     "tuned) to one component: read as named alternatives (as ecos does); SSP "
                     "1.0 applies them all, later ones winning: write one .ssd variant per set "
                     "instead (mgsta-cosim build does)"]


def test_a_set_name_that_cannot_name_a_file_is_refused(tmp_path):
    with pytest.raises(CoSimulationError, match=r"^Loop: parameter set 'a/b' cannot name an "
                                                r"\.ssd variant"):
        write_ssp(loop({"base": {}, "a/b": {"int.x0": 2.0}}), tmp_path / "x.ssp")


def test_the_osp_annotation_is_only_written_with_a_step(tmp_path):
    ssp = write_ssp(loop(), tmp_path / "Loop.ssp")
    with zipfile.ZipFile(ssp) as z:
        assert "osp:" not in z.read("SystemStructure.ssd").decode()
    assert NS["osp"] == "http://opensimulationplatform.com/SSP/OSPAnnotations"


@pytest.mark.parametrize("option", ["--variant", "--parameter-set"])
def test_simulate_selects_a_variant_by_either_option(ssp, tmp_path, option, capsys):
    out = tmp_path / f"{option}.csv"
    assert main(["simulate", str(ssp), option, "tuned", "--step", "0.1", "--out", str(out)]) == 0
    rows = np.loadtxt(out, delimiter=",", skiprows=1)
    header = out.read_text().splitlines()[0].split(",")
    assert np.allclose(rows[:, header.index("int.x")], 2.0 * 0.9 ** np.arange(11), rtol=1e-14)


def test_simulate_with_an_unknown_variant_is_one_line_exit_2(ssp, tmp_path, capsys):
    assert main(["simulate", str(ssp), "--variant", "other", "--out",
                 str(tmp_path / "r.csv")]) == 2
    assert capsys.readouterr().err.strip().splitlines() == [
        "error: Loop: no parameter set 'other' (the system has: base, half, tuned)"]


def test_the_unpacked_archive_holds_the_variants(ssp, tmp_path):
    system, _ = quiet_read(ssp)
    try:
        names = sorted(p.name for p in __import__("pathlib").Path(system.unpacked.name).iterdir())
        assert names == ["SystemStructure.ssd", "half.ssd", "resources", "tuned.ssd"]
    finally:
        system.unpacked.cleanup()
    shutil.rmtree(tmp_path, ignore_errors=True)


def test_a_broken_variant_is_left_out_with_a_warning(ssp, tmp_path):
    broken = tmp_path / "Broken.ssp"
    with zipfile.ZipFile(ssp) as z, zipfile.ZipFile(broken, "w") as out:
        for info in z.infolist():
            out.writestr(info, b"<not xml" if info.filename == "tuned.ssd" else z.read(info))
    system, lines = quiet_read(broken)
    try:
        assert list(system.parameter_sets) == ["base", "half"]
        assert len(lines) == 1 and lines[0].startswith("Broken.ssp: tuned.ssd is not valid XML")
        assert lines[0].endswith(": variant 'tuned' left out")
    finally:
        system.unpacked.cleanup()
