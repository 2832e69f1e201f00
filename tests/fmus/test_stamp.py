"""A models folder records the sources it was built from: a folder built by
other sources (an older checkout) is rebuilt by a plain `build_models`, a
current one is left alone."""
import hashlib
import json
import shutil

import pytest

from mgsta_cosim.fmus import build_all
from mgsta_cosim.fmus import stamp
from mgsta_cosim.fmus.build import fmu_files


@pytest.fixture
def copied(models, tmp_path):
    """A copy of the session's freshly built models folder (with its record)."""
    folder = tmp_path / "models"
    shutil.copytree(models, folder)
    return folder


def mtimes(folder):
    return {name: (folder / name).stat().st_mtime_ns for name in fmu_files()}


def test_a_fresh_build_records_the_current_sources(models):
    recorded = json.loads((models / stamp.BUILT_FROM).read_text())
    assert recorded == {"sources_sha256": stamp.sources_digest(),
                        "fmus": {name: hashlib.sha256((models / name).read_bytes()).hexdigest()
                                 for name in fmu_files()}}
    assert stamp.stale(models, fmu_files()) is None


def test_a_current_folder_is_left_alone(copied):
    before, log = mtimes(copied), []
    record = (copied / stamp.BUILT_FROM).stat().st_mtime_ns
    build_all(copied, force=False, log=log.append)
    assert log == [] and mtimes(copied) == before
    assert (copied / stamp.BUILT_FROM).stat().st_mtime_ns == record


@pytest.mark.parametrize("record,reason", [
    ('{"sources_sha256": "0000"}', "built from other sources"),
    (None, "no record of their sources"),
    ("not json", "no record of their sources"),
])
@pytest.mark.slow
def test_a_folder_built_from_other_sources_is_rebuilt(copied, record, reason):
    if record is None:
        (copied / stamp.BUILT_FROM).unlink()
    else:
        (copied / stamp.BUILT_FROM).write_text(record)
    assert reason in stamp.stale(copied, fmu_files())
    before, log = mtimes(copied), []
    build_all(copied, force=False, log=log.append)
    assert log[0].startswith(f"rebuilding the FMUs in {copied}: ") and reason in log[0]
    assert sorted(log[1:]) == sorted(f"building {copied / name}" for name in fmu_files())
    after = mtimes(copied)
    assert all(after[name] > before[name] for name in fmu_files())
    assert stamp.stale(copied, fmu_files()) is None


def test_an_empty_folder_is_not_stale(tmp_path):
    assert stamp.stale(tmp_path, fmu_files()) is None


def test_the_digest_covers_every_source_an_fmu_is_built_from():
    names = set(stamp._sources())
    for expected in ("fmu_sources/mgsta_controller_slave.py", "fmu_sources/vector_slave.py",
                     "fmu_sources/native/core/fmi2_core.c", "fmu_sources/native/mgsta/mgsta_model.h",
                     "fmu_sources/status_shim.c", "equations/mgsta.py", "fmus/native_build.py"):
        assert expected in names
    assert not [n for n in names if "__pycache__" in n]


def test_the_digest_changes_with_a_byte_a_name_or_a_file(tmp_path, monkeypatch):
    files = {name: tmp_path / name for name in ("a.py", "b.c")}
    for i, path in enumerate(files.values()):
        path.write_bytes(b"x = %d\n" % i)
    monkeypatch.setattr(stamp, "_sources", lambda: dict(files))
    first = stamp.sources_digest()
    assert stamp.sources_digest() == first
    files["b.c"].write_bytes(b"x = 2\n")
    changed = stamp.sources_digest()
    assert changed != first
    files["c.c"] = files.pop("b.c")
    assert stamp.sources_digest() not in (first, changed)
    files["d.h"] = tmp_path / "d.h"
    files["d.h"].write_bytes(b"")
    assert len({first, changed, stamp.sources_digest()}) == 3
