"""Shared fixtures: the FMUs are built once per test session from the
current sources into a temporary folder (never the user's models/)."""
from __future__ import annotations

import pytest

from mgsta_cosim import study


@pytest.fixture(scope="session")
def models(tmp_path_factory):
    """Folder holding freshly built OmniRobot, MGSTAController and Reference FMUs."""
    dest = tmp_path_factory.mktemp("models")
    study.build_models(dest, force=True, log=lambda *_: None)
    return dest
