"""Shared fixtures: the FMUs are built once per test session from the
current sources into a temporary folder (never the user's models/); the
engine's compiled step loop is cached in a session temporary folder too
(MGSTA_COSIM_CACHE, inherited by the CLI subprocesses), never the user's
cache. The slow tests come first, so that under pytest-xdist (a file to a
worker) the files with long tests are handed out first and the workers end
together."""
from __future__ import annotations

import os

import pytest

from mgsta_cosim import study


@pytest.fixture(scope="session")
def models(tmp_path_factory):
    """Folder holding freshly built OmniRobot, MGSTAController and Reference FMUs."""
    dest = tmp_path_factory.mktemp("models")
    study.build_models(dest, force=True, log=lambda *_: None)
    return dest


@pytest.fixture(scope="session", autouse=True)
def compile_cache(tmp_path_factory):
    """Point the engine's compile cache at a session temporary folder."""
    before = os.environ.get("MGSTA_COSIM_CACHE")
    folder = tmp_path_factory.mktemp("compile-cache")
    os.environ["MGSTA_COSIM_CACHE"] = str(folder)
    yield folder
    if before is None:
        del os.environ["MGSTA_COSIM_CACHE"]
    else:
        os.environ["MGSTA_COSIM_CACHE"] = before


def pytest_collection_modifyitems(items):
    """Put the tests marked slow first, each group in its collected order."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)
