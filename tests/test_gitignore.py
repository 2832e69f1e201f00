""".gitignore keeps what the README's commands and the shipped campaigns
write out of `git status`: the virtual environments, models/, out/, tune/
and each shipped campaign's default results folder (its `name`, else its
file name; a tune spec's is tune/)."""
import subprocess
from pathlib import Path

import pytest

from mgsta_cosim.campaign import load_spec

ROOT = Path(__file__).resolve().parents[1]


def ignored(path: str) -> bool:
    done = subprocess.run(["git", "-C", str(ROOT), "check-ignore", "-q", "--no-index", path],
                          capture_output=True)
    return done.returncode == 0


@pytest.mark.skipif(not (ROOT / ".git").exists(), reason="not a git checkout")
@pytest.mark.parametrize("path", [".venv/bin/python", ".venv-ci/lib/x", "models/OmniRobot.fmu",
                                  "models/ClosedLoopFMI3.ssp", "out/paper.csv", "tune/trials.csv",
                                  "c/runs.csv"])
def test_what_the_readme_writes_is_ignored(path):
    assert ignored(path)


@pytest.mark.skipif(not (ROOT / ".git").exists(), reason="not a git checkout")
@pytest.mark.parametrize("spec", sorted(p for p in (ROOT / "campaigns").glob("*.toml")
                                         if not p.name.startswith("tune")), ids=lambda p: p.name)
def test_each_shipped_campaign_s_default_folder_is_ignored(spec):
    folder = load_spec(spec).name or spec.stem
    assert ignored(f"{folder}/runs.csv")
    assert not ignored("campaigns/robustness.toml") and not ignored("README.md")
