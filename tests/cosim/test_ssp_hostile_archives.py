"""More hostile SSP archives (issue 18): a name that is both a file and a
folder, an XML encoding Python does not know, a full disk while
unpacking. `mgsta-cosim simulate X.ssp` and `info X.ssp` answer each in one
line with exit 2, never a traceback, and leave no temporary folder."""
import errno
import os
import shutil
import zipfile

import pytest

from c_fmus import built_fmus
from mgsta_cosim.cli import main
from mgsta_cosim.cosim import Component, CoSimulationError, System, read_ssp, write_ssp
from test_untrusted_files import archive, cli, ssp_with


@pytest.fixture
def gain():
    """The test Gain FMU, built before a test's private_tmp (built_fmus
    makes its folder with tempfile on first use)."""
    return built_fmus()["Gain"]


def entries_of(path):
    with zipfile.ZipFile(path) as z:
        return {n: z.read(n) for n in z.namelist()}


def good_entries(tmp_path):
    """The entries of an SSP of Integrator (resources/Integrator.fmu) and
    Gain (resources/Gain.fmu), linked both ways."""
    return entries_of(ssp_with(tmp_path, built_fmus()["Gain"], "good.ssp"))


def file_and_folder(tmp_path):
    """The Integrator's FMU moved to resources/Gain.fmu/x: Gain.fmu is a
    file and a folder."""
    entries = good_entries(tmp_path)
    ssd = entries.pop("SystemStructure.ssd").decode()
    entries["resources/Gain.fmu/x"] = entries.pop("resources/Integrator.fmu")
    entries["SystemStructure.ssd"] = ssd.replace('source="resources/Integrator.fmu"',
                                                 'source="resources/Gain.fmu/x"').encode()
    return archive(tmp_path / "both.ssp", entries.items())


def unknown_encoding(tmp_path):
    entries = good_entries(tmp_path)
    ssd = entries["SystemStructure.ssd"].decode()
    declaration = ssd[:ssd.index("?>") + 2]
    entries["SystemStructure.ssd"] = ssd.replace(
        declaration, '<?xml version="1.0" encoding="x-unknown"?>').encode()
    return archive(tmp_path / "encoding.ssp", entries.items())


CASES = {
    "file and folder": (file_and_folder,
                        "both.ssp: the archive holds resources/Gain.fmu both as a file and as a "
                        "folder"),
    "unknown encoding": (unknown_encoding,
                         "encoding.ssp: SystemStructure.ssd is not valid XML (unknown encoding: "
                         "x-unknown)"),
}


@pytest.mark.parametrize("command", ["simulate", "info"])
@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.slow
def test_a_hostile_archive_is_one_line_and_exit_2(tmp_path, case, command):
    make, reason = CASES[case]
    done = cli(command, make(tmp_path))
    assert done.returncode == 2 and "Traceback" not in done.stderr, done.stderr[-2000:]
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and reason in lines[0], lines


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_hostile_archive_leaves_no_temporary_folder(tmp_path, gain, private_tmp, case):
    make, reason = CASES[case]
    with pytest.raises(CoSimulationError) as info:
        read_ssp(make(tmp_path))
    assert str(info.value) == reason and os.listdir(private_tmp) == []


def test_an_unknown_encoding_in_a_parameter_file_is_one_line(tmp_path):
    system = System("Loop", [Component("g", built_fmus()["Gain"])], [],
                    parameter_sets={"base": {"g.k": 2.0}})
    entries = entries_of(write_ssp(system, tmp_path / "sets.ssp"))
    [name] = [n for n in entries if n.endswith(".ssv")]
    text = entries[name].decode()
    entries[name] = text.replace(text[:text.index("?>") + 2],
                                 '<?xml version="1.0" encoding="x-unknown"?>').encode()
    with pytest.raises(CoSimulationError) as info:
        read_ssp(archive(tmp_path / "ssv.ssp", entries.items()))
    assert str(info.value).endswith("is not valid XML (unknown encoding: x-unknown)")


def full_disk(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


@pytest.mark.parametrize("command", ["simulate", "info"])
def test_a_full_disk_while_unpacking_is_one_line_and_exit_2(tmp_path, gain, private_tmp, monkeypatch,
                                                           capsys, command):
    """ENOSPC from the write of an unpacked entry (monkeypatched: no real
    full disk here)."""
    good = ssp_with(tmp_path, gain, "good.ssp")
    monkeypatch.setattr(shutil, "copyfileobj", full_disk)
    code = main([command, str(good), *(["--out", str(tmp_path / "o.csv")]
                                       if command == "simulate" else [])])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err == ("error: good.ssp: cannot unpack SystemStructure.ssd into a temporary folder "
                   "(No space left on device)\n")
    assert os.listdir(private_tmp) == [] and not (tmp_path / "o.csv").exists()
