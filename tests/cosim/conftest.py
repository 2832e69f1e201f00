"""Fixtures the engine's tests share."""
import tempfile

import pytest


@pytest.fixture
def private_tmp(tmp_path, monkeypatch):
    """A private temporary folder for everything tempfile creates (so a test
    can check that nothing is left behind)."""
    folder = tmp_path / "tmp"
    folder.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(folder))
    return folder
