"""Reproducible builds (issue 27): the same sources give the same bytes.

A second build (in another folder) equals the session's build file for
file; the GUIDs follow the contents (an edited C file or interface gives
another); no build path is in a binary; every zip has fixed times, order
and permissions."""
import filecmp
import os
import re
import shutil
import tempfile
import uuid
import zipfile
from datetime import datetime, timezone

import pytest

from mgsta_cosim import study
from mgsta_cosim.cosim import CoSimulationError
from mgsta_cosim.cosim.archive import SOURCE_DATE_EPOCH, ZIP_EPOCH, build_time, write_zip
from mgsta_cosim.cosim.compiler import compiler
from mgsta_cosim.fmus import FMI3_FMUS, NATIVE_FMUS, native_build, stamp
from mgsta_cosim.fmus.pythonfmu_build import identify
from mgsta_cosim.fmus.toolchain import compile_shared, source_dir


def test_two_builds_from_the_same_sources_are_byte_identical(models, tmp_path):
    again = tmp_path / "again"
    study.build_models(again, force=True, log=lambda *_: None)
    names = sorted(p.name for p in models.iterdir())
    assert names == sorted(p.name for p in again.iterdir())
    assert sum(n.endswith((".fmu", ".ssp")) for n in names) == 12
    match, mismatch, errors = filecmp.cmpfiles(models, again, names, shallow=False)
    assert (mismatch, errors) == ([], [])


def test_every_member_has_the_fixed_time_order_and_permissions(models):
    for path in sorted(models.glob("*.fmu")) + sorted(models.glob("*.ssp")):
        with zipfile.ZipFile(path) as z:
            infos = z.infolist()
        assert [i.filename for i in infos] == sorted(i.filename for i in infos), path.name
        assert {(i.date_time, i.external_attr >> 16, i.compress_type) for i in infos} == \
            {((1980, 1, 1, 0, 0, 0), 0o100644, zipfile.ZIP_DEFLATED)}, path.name


def _guid(fmu):
    """The GUID (instantiation token) of an FMU file, read from its XML text."""
    with zipfile.ZipFile(fmu) as z:
        text = z.read("modelDescription.xml").decode()
    return re.search(r'\s(?:guid|instantiationToken)="([^"]*)"', text)[1]


def test_the_guids_are_derived_from_the_contents_and_all_differ(models):
    guids = {p.name: _guid(p) for p in models.glob("*.fmu")}
    assert len(set(guids.values())) == len(guids) == 9
    for spec in (*NATIVE_FMUS, *FMI3_FMUS):
        assert guids[f"{spec.name}.fmu"] == \
            native_build.native_guid(spec, models / f"{spec.twin}.fmu")
    for name, guid in guids.items():
        assert uuid.UUID(guid).version == 5, name
        assert re.fullmatch(r"\{[0-9a-f]{8}(-[0-9a-f]{4}){3}-[0-9a-f]{12}\}", guid), name


def test_content_guid_follows_the_parts_and_their_boundaries():
    first = stamp.content_guid(b"ab", b"c")
    assert stamp.content_guid(b"ab", b"c") == first
    assert stamp.content_guid(b"a", b"bc") != first     # the same bytes, other parts
    assert stamp.content_guid(b"ab", b"d") != first


def test_an_edited_c_source_gives_the_native_twins_other_guids(models, tmp_path, monkeypatch):
    spec = NATIVE_FMUS[0]
    twin = models / f"{spec.twin}.fmu"
    before = native_build.native_guid(spec, twin)
    copy = tmp_path / "fmu_sources"
    shutil.copytree(source_dir(), copy)
    monkeypatch.setattr(native_build, "source_dir", lambda: copy)
    assert native_build.native_guid(spec, twin) == before   # a copy of the same sources
    edited = sorted((copy / "native" / spec.folder).glob("*.c"))[0]
    edited.write_text(edited.read_text() + "\n/* edited */\n")
    assert native_build.native_guid(spec, twin) != before


def test_another_interface_gives_the_python_fmu_another_guid(models):
    with zipfile.ZipFile(models / "Reference.fmu") as z:
        entries = {n: z.read(n) for n in z.namelist()}
    shipped = dict(entries)
    assert identify(entries) == _guid(models / "Reference.fmu")
    assert entries == shipped            # the shipped one is what identify makes of it
    entries["modelDescription.xml"] = entries["modelDescription.xml"].replace(
        b'author="mgsta-cosim"', b'author="someone else"')
    other = identify(entries)
    assert other != _guid(models / "Reference.fmu")
    assert f'guid="{other}"'.encode() in entries["modelDescription.xml"]


def test_source_date_epoch_sets_the_build_time(monkeypatch, tmp_path):
    monkeypatch.delenv(SOURCE_DATE_EPOCH, raising=False)
    assert build_time() == ZIP_EPOCH
    monkeypatch.setenv(SOURCE_DATE_EPOCH, "1700000000")
    assert build_time() == datetime(2023, 11, 14, 22, 13, 20, tzinfo=timezone.utc)
    with zipfile.ZipFile(write_zip(tmp_path / "a.zip", {"b": b"2", "a": b"1"})) as z:
        assert [(i.filename, i.date_time) for i in z.infolist()] == \
            [("a", (2023, 11, 14, 22, 13, 20)), ("b", (2023, 11, 14, 22, 13, 20))]
    monkeypatch.setenv(SOURCE_DATE_EPOCH, "0")        # before 1980: a zip's earliest
    assert build_time() == ZIP_EPOCH
    monkeypatch.setenv(SOURCE_DATE_EPOCH, "yesterday")
    with pytest.raises(CoSimulationError, match="SOURCE_DATE_EPOCH"):
        build_time()


def test_the_order_given_does_not_change_the_bytes(tmp_path):
    one = write_zip(tmp_path / "1.zip", {"x/b.txt": b"b", "a.txt": b"a" * 100})
    two = write_zip(tmp_path / "2.zip", {"a.txt": b"a" * 100, "x/b.txt": b"b"})
    assert one.read_bytes() == two.read_bytes()


def _build_paths():
    """The byte strings a binary must not hold: the source tree's and the
    temporary folders' absolute paths."""
    return [str(source_dir().parent).encode(), tempfile.gettempdir().encode() + b"/"]


def test_no_build_path_in_the_binaries(models):
    for fmu in sorted(models.glob("*.fmu")):
        with zipfile.ZipFile(fmu) as z:
            for name in [n for n in z.namelist() if n.startswith("binaries/")]:
                data = z.read(name)
                assert not [p for p in _build_paths() if p in data], f"{fmu.name}:{name}"


def test_debug_info_and_file_names_hold_no_build_path(tmp_path, monkeypatch):
    folder = tmp_path / "a" / "b"     # inside the current folder: mapped whole, not as ./a/b
    folder.mkdir(parents=True)
    source = folder / "where.c"
    source.write_text('const char *where(void) { return __FILE__; }\n')
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("CC", f"{compiler()} -g")    # debug info names the source's folder
    data = compile_shared([source], folder / "where.so").read_bytes()
    assert b"where.c" in data
    assert b"a/b/where.c" not in data
    assert str(tmp_path).encode() not in data and os.fsencode(tempfile.gettempdir()) + b"/" not in data
