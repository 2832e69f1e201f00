"""The LICENSE file is the license pyproject.toml declares, with the
holder of its authors, and pyproject ships it in the sdist and wheel."""
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:   # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
MIT_GRANT = "Permission is hereby granted, free of charge, to any person obtaining a copy"
DEFAULT_HOLDER = "the mgsta-cosim developers"


def project() -> dict:
    """The [project] table of pyproject.toml."""
    return tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]


def test_license_file_is_the_mit_license_pyproject_declares():
    declared = project()
    assert declared["license"] == "MIT"
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("MIT License\n")
    assert MIT_GRANT in " ".join(text.split())
    holder = ", ".join(a["name"] for a in declared.get("authors", [])) or DEFAULT_HOLDER
    assert f"Copyright (c) 2026 {holder}" in text


def test_pyproject_ships_the_license_file():
    patterns = project().get("license-files", [])
    assert [p for p in patterns if list(ROOT.glob(p)) == [ROOT / "LICENSE"]]
