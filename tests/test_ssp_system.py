"""ClosedLoop.ssp and `simulate_system` / `mgsta-cosim simulate`: the paper's
values in the parameter sets, agreement with the monolithic loop, input
tables, and one clear line for every kind of bad system file."""
import math
import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from fmus import built_fmus
from mgsta_cosim import monolithic
from mgsta_cosim.master import Component, Connection
from mgsta_cosim.results import read_csv, write_csv
from mgsta_cosim.ssp import open_ssp, write_ssp
from mgsta_cosim.study import vectors
from mgsta_cosim.system import System, simulate_system

TABLE_I = {"m1": 2.8, "m2": 0.38, "J1": 0.0608, "J2": 3.24e-4, "J3": 4.69e-4, "L": 0.11,
           "l1": 0.1524, "l2": 0.1505, "r": 0.042, "Jm": 5.7e-7, "ka": 0.013, "ra": 1.9,
           "re": 58.0, "fv[1]": 1e-4, "fd[1]": 1e-4}
GAINS = {"k1": 42.0, "k2": 13.0, "alpha": 1.0, "beta": 1.0, "b": 3.0, "p": 0.4,
         "Theta[1]": 2.0, "Theta[2]": 2.0, "Theta[3]": 2.0}
DISTURBANCE = ((0.5, 0.5, 0.05), (1.0, 1.0, 2.0), (0.0, np.pi / 2, 0.0))


def cli(*args):
    return subprocess.run([sys.executable, "-m", "mgsta_cosim.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_closed_loop_ssp_holds_the_paper_values(models):
    with open_ssp(models / "ClosedLoop.ssp") as system:
        assert [c.name for c in system.components] == ["robot", "controller", "reference"]
        assert len(system.connections) == 16
        assert list(system.parameter_sets) == ["paper", "disturbed"]
        paper, disturbed = system.parameter_sets["paper"], system.parameter_sets["disturbed"]
    for name, value in TABLE_I.items():
        assert paper[f"robot.{name}"] == pytest.approx(value, rel=1e-12)
    for name, value in GAINS.items():
        assert paper[f"controller.{name}"] == pytest.approx(value, rel=1e-12)
    assert [paper[f"reference.velocity[{i}]"] for i in (1, 2, 3)] == [0.5, 0.5, 0.0]
    assert paper["reference.start[3]"] == pytest.approx(math.pi / 4)
    assert paper["robot.integrator"] == 1 and paper["robot.substeps"] == 1
    changed = {k: v for k, v in disturbed.items() if paper[k] != v}
    assert changed == {"robot.w_amp[1]": 0.5, "robot.w_freq[1]": 1.0, "robot.w_amp[2]": 0.5,
                       "robot.w_freq[2]": 1.0, "robot.w_phase[2]": pytest.approx(math.pi / 2),
                       "robot.w_amp[3]": 0.05, "robot.w_freq[3]": 2.0}


@pytest.mark.parametrize("scenario", ["paper", "disturbed"])
def test_ssp_run_equals_the_monolithic_loop(models, scenario):
    data = simulate_system(models / "ClosedLoop.ssp", stop_time=2.0, parameter_set=scenario)
    mono = monolithic.simulate_closed_loop(
        2.0, 1e-3, disturbance=DISTURBANCE if scenario == "disturbed" else ((0,) * 3,) * 3)
    for name, size in (("robot.q", 3), ("controller.s", 3), ("controller.nu", 4)):
        assert np.abs(vectors(data, name, size) - vectors(mono, name, size)).max() <= 1e-9


def test_input_table_drives_the_disturbance(models, tmp_path):
    """The paper set plus w(t) from a table = the disturbed set (the robot
    holds w over each step, the table is sampled at the communication points)."""
    t = np.arange(2001) * 1e-3
    names = ["time", "robot.w[1]", "robot.w[2]", "robot.w[3]"]
    table = np.rec.fromarrays([t, 0.5 * np.sin(t), 0.5 * np.cos(t), 0.05 * np.sin(2 * t)], names=names)
    write_csv(table, tmp_path / "w.csv")
    ssp = models / "ClosedLoop.ssp"
    driven = simulate_system(ssp, stop_time=2.0, parameter_set="paper", input=tmp_path / "w.csv")
    disturbed = simulate_system(ssp, stop_time=2.0, parameter_set="disturbed")
    assert np.array_equal(driven["robot.w[2]"], table["robot.w[2]"])
    assert np.abs(vectors(driven, "robot.q", 3) - vectors(disturbed, "robot.q", 3)).max() <= 1e-12
    undisturbed = simulate_system(ssp, stop_time=2.0, parameter_set="paper")
    assert np.abs(vectors(driven, "controller.v", 3) - vectors(undisturbed, "controller.v", 3)).max() > 1e-2


def test_run_is_simulate_of_the_ssp(models, tmp_path, capsys):
    """`mgsta-cosim run` is a thin layer: its CSV equals `simulate` of
    ClosedLoop.ssp. (In-process: a separate `run` process has been seen to
    abort at exit, in libgfortran's finalizer, after writing everything.)"""
    from mgsta_cosim.cli import main

    assert main(["run", "--scenario", "disturbed", "--stop-time", "0.3", "--models", str(models),
                 "--out", str(tmp_path), "--controller", "python"]) == 0
    assert main(["simulate", str(models / "ClosedLoop.ssp"), "--parameter-set", "disturbed",
                 "--stop-time", "0.3", "--out", str(tmp_path / "ssp.csv")]) == 0
    assert np.array_equal(read_csv(tmp_path / "disturbed.csv"), read_csv(tmp_path / "ssp.csv"))


def test_simulate_records_what_is_asked(models, tmp_path):
    out = tmp_path / "r.csv"
    done = cli("simulate", models / "ClosedLoop.ssp", "--stop-time", "0.2", "--algorithm", "jacobi",
               "--record", "robot.q[1]", "controller.nu[1]", "--out", out)
    assert done.returncode == 0, done.stderr
    assert out.read_text().splitlines()[0] == "time,robot.q[1],controller.nu[1]"
    assert len(read_csv(out)) == 201


# --- bad system files ------------------------------------------------------

@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """An unpacked SSP of test FMUs: int.x -> g.u, g.y -> int.u, l (Logic)."""
    fmus = built_fmus()
    folder = tmp_path_factory.mktemp("base")
    system = System("Loop", [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"]),
                             Component("l", fmus["Logic"])],
                    [Connection("int.x", "g.u"), Connection("g.y", "int.u")],
                    {"base": {"int.x0": 1.0, "g.k": -0.5}}, stop_time=1.0)
    with zipfile.ZipFile(write_ssp(system, folder / "Loop.ssp")) as z:
        z.extractall(folder / "unpacked")
    return folder / "unpacked"


def variant(base, tmp_path, *edits, file="SystemStructure.ssd"):
    """An .ssp of `base` with text replacements (old, new) in `file`."""
    folder = tmp_path / "variant"
    shutil.copytree(base, folder)
    text = (folder / file).read_text()
    for old, new in edits:
        assert old in text
        text = text.replace(old, new, 1)
    (folder / file).write_text(text)
    ssp = tmp_path / "Variant.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        for path in folder.rglob("*"):
            z.write(path, path.relative_to(folder))
    return ssp


LINK = '<ssd:Connection startElement="int" startConnector="x" endElement="g" endConnector="u" />'
BAD = {
    "missing FMU": ([('source="resources/Gain.fmu"', 'source="resources/Nope.fmu"')],
                    ["g: FMU file not found: resources/Nope.fmu"]),
    "unknown instance": ([(LINK, LINK.replace('endElement="g"', 'endElement="h"'))],
                         ["connection int.x -> h.u: unknown instance 'h'"]),
    "unknown variable": ([(LINK, LINK.replace('endConnector="u"', 'endConnector="v"'))],
                         ["connection int.x -> g.v: no variable 'v' in g (Gain)"]),
    "output to output": ([(LINK, LINK.replace('endConnector="u"', 'endConnector="y"'))],
                         ["connection int.x -> g.y: g.y is an output, not an input"]),
    "input fed twice": ([(LINK, LINK + LINK.replace('endElement="g" endConnector="u"',
                                                    'endElement="int" endConnector="u"'))],
                        ["input int.u is fed twice (int.x and g.y)"]),
    "type mismatch": ([(LINK, LINK.replace('startElement="int" startConnector="x"',
                                           'startElement="l" startConnector="count"'))],
                      ["connection l.count -> g.u: type mismatch, l.count is Integer and g.u is Real"]),
    "connector kind": ([('<ssd:Connector name="u" kind="input">\n            <ssc:Real />\n'
                         '          </ssd:Connector>\n          <ssd:Connector name="y"',
                         '<ssd:Connector name="u" kind="output">\n            <ssc:Real />\n'
                         '          </ssd:Connector>\n          <ssd:Connector name="y"')],
                       ["g.u: connector kind output, but the FMU variable is input"]),
    "two problems": ([('source="resources/Gain.fmu"', 'source="resources/Nope.fmu"'),
                      (LINK, '<ssd:Connection startElement="l" startConnector="count" '
                             'endElement="l" endConnector="flag" />')],
                     ["g: FMU file not found: resources/Nope.fmu",  # links to g: not checked
                      "connection l.count -> l.flag: type mismatch, l.count is Integer "
                      "and l.flag is Boolean"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_system_file_gives_one_line_each(base, tmp_path, case):
    edits, lines = BAD[case]
    out = tmp_path / "out.csv"
    done = cli("simulate", variant(base, tmp_path, *edits), "--out", out)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [f"error: {line}" for line in lines]
    assert not out.exists()  # nothing ran


def test_parameter_that_is_not_a_parameter(base, tmp_path):
    ssp = variant(base, tmp_path, ('<ssv:Parameter name="k">', '<ssv:Parameter name="y">'),
                  file="resources/base/g.ssv")
    done = cli("simulate", ssp)
    assert done.returncode == 2
    assert done.stderr.splitlines() == ["error: g.y is an output, not a parameter: "
                                        "its value cannot be set"]


@pytest.mark.parametrize("args,line", [
    (["--step", "0"], "must be a positive number"),
    (["--step", "-0.1"], "must be a positive number"),
    (["--parameter-set", "nope"], "error: Loop: no parameter set 'nope' (the system has: base)"),
    (["--record", "g.nope"], "error: record: no variable 'nope' in g (Gain)"),
])
def test_bad_option_gives_one_line(base, tmp_path, args, line):
    done = cli("simulate", variant(base, tmp_path), *args)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    errors = [text for text in done.stderr.splitlines() if "error" in text]  # after argparse's usage
    assert len(errors) == 1 and line in errors[0]


def test_step_not_dividing_the_stop_time_says_where_it_stops(base, tmp_path):
    out = tmp_path / "out.csv"
    done = cli("simulate", variant(base, tmp_path), "--step", "0.3", "--out", out)
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip() == ("warning: step 0.3 s does not divide the span 1 s into whole "
                                   "steps: the run stops at t = 0.9 s after 3 step(s)")
    data = read_csv(out)
    assert np.allclose(data["time"], [0, 0.3, 0.6, 0.9]) and np.allclose(data["int.x"], 0.85 ** np.arange(4))


def test_not_an_ssp(tmp_path):
    (tmp_path / "x.ssp").write_text("hello")
    done = cli("simulate", tmp_path / "x.ssp")
    assert done.returncode == 2 and done.stderr.strip() == f"error: {tmp_path / 'x.ssp'}: not an SSP archive (zip)"
    done = cli("simulate", tmp_path / "y.ssp")
    assert done.returncode == 2 and done.stderr.strip() == f"error: system file not found: {tmp_path / 'y.ssp'}"
