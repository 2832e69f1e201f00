"""`design` CLI: JSON content, table, and one-line errors."""
import json

import pytest

from mgsta_cosim.cli import main


@pytest.mark.slow
def test_academic_json(capsys):
    assert main(["design", "academic", "--gbar", "0.2", "--directions", "16", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["feasib_cond"] is True
    assert out["samples"]["pairs"] == out["samples"]["contexts"] * out["samples"]["states"]
    assert out["constants"]["g_m"] == pytest.approx(1.6)
    assert out["q_check"]["min_eig_exact"] > 0


@pytest.mark.slow
def test_academic_infeasible_table_names_the_step(capsys):
    assert main(["design", "academic", "--gbar", "0.3", "--directions", "16"]) == 0
    text = capsys.readouterr().out
    assert "FAILS" in text and "Algorithm 1 step 3 infeasible" in text


@pytest.mark.parametrize("argv", [["design", "academic", "--gbar", "1.5"],
                                  ["design", "robot", "--theta-max", "2"],
                                  ["design", "academic", "--b", "-1"],
                                  ["design", "robot", "--grid", "1"],
                                  ["design", "robot", "--grid", "x"]])
def test_bad_option_is_one_clear_line_and_a_hint(argv, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    command = " ".join(["mgsta-cosim", *argv[:2]])
    out, err = capsys.readouterr()
    error, hint = err.splitlines()  # exactly two lines, no usage dump
    assert error.startswith(f"{command}: error: argument {argv[2]}: ")
    assert "invalid" not in error  # our own message, not argparse's "invalid _count value"
    assert hint == f"hint: {command} --help" and out == ""


@pytest.mark.slow
def test_robot_progress_goes_to_stderr_and_json_stays_valid(capsys):
    """The cheapest robot design that reaches every stage (the matched
    nominal is feasible, so the Q check runs)."""
    assert main(["design", "robot", "--nominal", "matched", "--p", "0.5", "--directions", "2", "--grid", "2",
                 "--json"]) == 0
    out, err = capsys.readouterr()
    result = json.loads(out)
    lines = err.splitlines()
    assert f"design: estimating constants ({result['samples']['pairs']:,} pairs)..." in lines
    assert f"design: Q check ({result['q_check']['pairs']:,} pairs)..." in lines
    assert any(line.startswith("design: Q check of k1 = 42, k2 = 13 over 12 values of p2 (")
               for line in lines)
    assert "design:" not in out


def test_academic_simulated_boundary_json_and_table(monkeypatch, capsys):
    """--simulated-boundary: the theorem's bracket (real, around sqrt(5) - 2) and the
    simulated one (here of a stand-in verdict that converges below 0.6) side by
    side, in the table and in --json; the bracket is as wide as the tolerance."""
    from mgsta_cosim.design import boundary as bd

    def fake(plant, k1, k2, **kw):
        ok = plant.gbar < 0.6
        return bd.Verdict(plant.gbar, ok, False, 1e-6 if ok else 1.0, "greedy", 6.0)

    monkeypatch.setattr(bd, "run", fake)
    argv = ["design", "academic", "--directions", "8", "--simulated-boundary"]
    assert main(argv + ["--json"]) == 0
    b = json.loads(capsys.readouterr().out)["boundary"]
    assert b["theorem"]["lo"] <= b["sqrt5_minus_2"] + 1e-3 and b["theorem"]["width"] <= 1e-4
    s = b["simulated"]
    assert s["lo"] < 0.6 <= s["hi"] and s["width"] <= 1e-3 and s["failing_switchings"] == ["greedy"]
    assert b["ratio"] == pytest.approx(s["lo"] / b["theorem"]["lo"])
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "largest gbar, Theorem 1 (eq:FeasibCond): [0.236" in text
    assert f"[{s['lo']:.4f}, {s['hi']:.4f}]" in text


def test_academic_figure_in_a_missing_directory_is_one_line(tmp_path, capsys):
    assert main(["design", "academic", "--figure", str(tmp_path / "no" / "f.png")]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1 and "--figure" in err


def test_robot_at_p_below_one_half_is_refused_with_one_line(capsys):
    """The paper's p = 0.4 with the corrected d fbar2/dt: the constants and
    (eq:FeasibCond) are printed, Algorithm 1 is replaced by one line."""
    assert main(["design", "robot", "--nominal", "matched", "--directions", "2", "--grid", "2",
                 "--disturbed"]) == 0
    out, _ = capsys.readouterr()
    refused = [line for line in out.splitlines() if line.startswith("not certified:")]
    assert len(refused) == 1 and "Assumption 1.2 fails at p = 0.4" in refused[0]
    assert "w'(t)" in refused[0] and "Theta^3 q~" in refused[0]
    assert "Algorithm 1:" not in out and "Q check" not in out and "(eq:FeasibCond)" in out


def test_robot_kappa_includes_payload_and_effectiveness(capsys):
    assert main(["design", "robot", "--nominal", "matched", "--directions", "2", "--grid", "2",
                 "--payload-mass", "0.7", "--effectiveness", "0.6,1,1,1", "--json"]) == 0
    out, err = capsys.readouterr()
    kappa = json.loads(out)["kappa"]
    assert "payload 0.7 kg" in err and "0.6,1,1,1" in err
    assert len(kappa) == 3 and min(kappa) < 0.8 and max(kappa) <= 1.0 + 1e-12
