"""An FMU file's identity for a run's record: the SHA-256 of its bytes and
the GUID of its modelDescription, against hashlib and ElementTree."""
import hashlib
import xml.etree.ElementTree as ET
import zipfile

import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import CoSimulationError
from mgsta_cosim.cosim.fingerprint import fmu_fingerprint, sha256_file


def guid_of(fmu):
    """The guid attribute of the FMU's modelDescription.xml, read with zipfile + ElementTree."""
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml")).attrib["guid"]


def test_sha256_of_a_file_over_several_chunks(tmp_path):
    data = bytes(range(256)) * 20000          # 5 MB: five chunks of 1 MiB and a rest
    path = tmp_path / "blob"
    path.write_bytes(data)
    assert sha256_file(path) == hashlib.sha256(data).hexdigest()
    (tmp_path / "empty").write_bytes(b"")
    assert sha256_file(tmp_path / "empty") == hashlib.sha256(b"").hexdigest()


@pytest.mark.parametrize("name", ["Gain", "Integrator"])
def test_fingerprint_of_an_fmu(name):
    fmu = built_fmus()[name]
    assert fmu_fingerprint(fmu) == {"file": fmu.name,
                                    "sha256": hashlib.sha256(fmu.read_bytes()).hexdigest(),
                                    "guid": guid_of(fmu)}


def test_two_fmus_differ():
    a, b = (fmu_fingerprint(built_fmus()[n]) for n in ("Gain", "Integrator"))
    assert a["sha256"] != b["sha256"] and a["guid"] != b["guid"]


def test_a_file_that_is_no_fmu_is_one_line_naming_it(tmp_path):
    bad = tmp_path / "bad.fmu"
    bad.write_text("not a zip")
    with pytest.raises(CoSimulationError, match=r"^bad\.fmu: not a zip archive"):
        fmu_fingerprint(bad)
