"""`mgsta-cosim design certify SPEC.toml [--json]` (issue 21, item 2): the
largest certified box for each structure, its bounds, a bad spec in one
line, and the shipped campaign's figures (slow)."""
import json

import pytest

from mgsta_cosim.cli import main

SPEC = """scenario = "paper"
runs = 4
[parameters]
"robot.ka" = {percent = 50}
"robot.ra" = {percent = 50}
"robot.fv[1]" = {percent = 50}
"""


def test_json_gives_both_structures_with_bounds(tmp_path, capsys):
    """k_a, r_a -+ 50 %: the normalised law's closed form eps* = 6/7 (tests/design/test_box.py)."""
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    assert main(["design", "certify", str(spec), "--json", "--tol", "0.001"]) == 0
    out, err = capsys.readouterr()
    result = json.loads(out)
    paper, normalised = result["structures"]["paper"], result["structures"]["normalised"]
    assert normalised["inner"] <= 6 / 7 <= normalised["outer"] < 6 / 7 * 1.0011
    assert 0 < paper["inner"] <= paper["outer"] < normalised["inner"]
    assert paper["held"] == ["robot.fv[1]"] and "robot.ka" in paper["breaker"]
    assert result["nominal"] == "matched" and "Assumption 1.2 fails at p = 0.4" in result["assumption_1_2"]
    assert "design: certifying the box of the paper structure" in err


def test_text_names_the_bounds_and_the_breaking_plant(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    assert main(["design", "certify", str(spec), "--structure", "normalised"]) == 0
    out = capsys.readouterr().out
    assert "structure 'normalised'" in out and "structure 'paper'" not in out
    assert "inner bound" in out and "outer bound" in out and "breaking plant" in out
    assert "binding: (eq:FeasibCond)" in out


def test_the_spec_nominal_is_not_certified_at_the_centre(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC)
    assert main(["design", "certify", str(spec), "--nominal", "spec", "--structure", "paper"]) == 0
    assert "not certified even at the centre (eps = 0)" in capsys.readouterr().out


@pytest.mark.parametrize("text, problem", [
    ('runs = 2\n[parameters]\n"robot.nope" = {percent = 5}\n', "robot.nope"),
    ("runs = [\n", "spec"),
])
def test_a_bad_spec_is_one_line_and_exit_2(tmp_path, capsys, text, problem):
    spec = tmp_path / "bad.toml"
    spec.write_text(text)
    assert main(["design", "certify", str(spec)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1 and err.startswith("error: ")
    assert problem in err


def test_a_missing_spec_is_one_line(tmp_path, capsys):
    assert main(["design", "certify", str(tmp_path / "none.toml")]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_the_shipped_campaign(capsys):
    """The paper's structure is certified on well under 1 % of the box, the
    normalised one on about a third (docs/design.md, section 7)."""
    assert main(["design", "certify", "campaigns/robustness.toml", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)["structures"]
    assert 0.005 < result["paper"]["inner"] <= result["paper"]["outer"] < 0.01
    assert 0.2 < result["normalised"]["inner"] <= result["normalised"]["outer"] < 0.5
    assert result["paper"]["checked"]["total"] == 345
