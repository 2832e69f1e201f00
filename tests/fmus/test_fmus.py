"""The three FMUs are valid FMI 2.0 and load, run and free cleanly."""
import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from helpers import get, open_fmu, put

NAMES = ("OmniRobot", "MGSTAController", "Reference")


@pytest.mark.parametrize("name", NAMES)
def test_fmpy_validate_finds_no_problem(models, name):
    assert validate_fmu(str(models / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", NAMES)
def test_load_run_free_twice_in_one_process(models, name):
    for _ in range(2):
        with open_fmu(models / f"{name}.fmu") as (fmu, vr):
            for k in range(5):
                fmu.doStep(k * 1e-3, 1e-3)


def test_two_different_fmus_side_by_side(models):
    with open_fmu(models / "Reference.fmu", "ref") as (ref, rvr), \
            open_fmu(models / "MGSTAController.fmu", "ctl") as (ctl, cvr):
        for k in range(10):
            put(ctl, cvr, "qd", get(ref, rvr, "qd", 3))
            ref.doStep(k * 1e-3, 1e-3)
            ctl.doStep(k * 1e-3, 1e-3)
        qd = get(ref, rvr, "qd", 3)
    assert qd == pytest.approx([0.005, 0.005, np.pi / 4], abs=1e-15)


def test_interface_contract(models):
    """Names, causalities and direct feedthrough of the public interface."""
    def described(name):
        md = read_model_description(str(models / f"{name}.fmu"))
        return md, {v.name: v.causality for v in md.modelVariables}

    md, robot = described("OmniRobot")
    for v in ["nu[1]", "nu[4]", "w[3]"]:
        assert robot[v] == "input"
    for v in ["q[1]", "q[3]", "dq[3]"]:
        assert robot[v] == "output"
    for v in ["m1", "m2", "J1", "J2", "J3", "L", "l1", "l2", "r", "Jm", "ka", "ra", "re",
              "fv[3]", "fd[3]", "q0[3]", "dq0[3]", "integrator", "substeps",
              "w_amp[3]", "w_freq[3]", "w_phase[3]"]:
        assert robot[v] == "parameter", v
    assert all(u.dependencies == [] for u in md.outputs)  # declared: no feedthrough

    md, ctl = described("MGSTAController")
    for v in ["q[3]", "dq[3]", "qd[3]", "dqd[3]"]:
        assert ctl[v] == "input"
    for v in ["nu[4]", "u[3]", "s[3]", "v[3]"]:
        assert ctl[v] == "output"
    for v in ["k1", "k2", "alpha", "beta", "b", "p", "Theta[3]", "Mn[3]", "kan", "ran", "ren",
              "L", "r", "v0[3]"]:
        assert ctl[v] == "parameter", v
    deps = {u.variable.name: {d.name for d in u.dependencies} for u in md.outputs}
    inputs = {f"{n}[{i}]" for n in ("q", "dq", "qd", "dqd") for i in (1, 2, 3)}
    assert deps["nu[1]"] == inputs and deps["s[2]"] == inputs and deps["u[3]"] == inputs
    assert deps["v[1]"] == set()

    md, ref = described("Reference")
    assert {ref[f"qd[{i}]"] for i in (1, 2, 3)} == {"output"}
    assert ref["shape"] == "parameter"
