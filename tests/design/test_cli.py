"""`design` CLI: JSON content, table, and one-line errors."""
import json

import pytest

from mgsta_cosim.design.cli import main


def test_academic_json(capsys):
    assert main(["design", "academic", "--gbar", "0.2", "--directions", "16", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasib_cond"] is True
    assert out["samples"]["pairs"] == out["samples"]["contexts"] * out["samples"]["states"]
    assert out["constants"]["g_m"] == pytest.approx(1.6)
    assert out["q_check"]["min_eig_exact"] > 0


def test_academic_infeasible_table_names_the_step(capsys):
    assert main(["design", "academic", "--gbar", "0.3", "--directions", "16"]) == 0
    text = capsys.readouterr().out
    assert "FAILS" in text and "Algorithm 1 step 3 infeasible" in text


@pytest.mark.parametrize("argv", [["design", "academic", "--gbar", "1.5"],
                                  ["design", "robot", "--theta-max", "2"],
                                  ["design", "academic", "--b", "-1"],
                                  ["design", "robot", "--grid", "1"]])
def test_bad_option_is_one_clear_line(argv, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("mgsta-cosim design") and "error:" in err[-1]
