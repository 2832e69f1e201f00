"""SSP files and `mgsta-cosim simulate` on systems of small test FMUs: one
clear line for every kind of bad system file or option."""
import shutil
import subprocess
import sys
import tempfile
import zipfile

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, System, read_csv, write_ssp


def cli(*args):
    """`mgsta-cosim *args` in a fresh empty folder (a default output such as
    simulate's out/ lands there, not in the repository)."""
    with tempfile.TemporaryDirectory() as cwd:
        return subprocess.run([sys.executable, "-m", "mgsta_cosim.cli", *map(str, args)],
                              capture_output=True, text=True, timeout=300, cwd=cwd)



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
@pytest.mark.slow
def test_bad_system_file_gives_one_line_each(base, tmp_path, case):
    edits, lines = BAD[case]
    out = tmp_path / "out.csv"
    done = cli("simulate", variant(base, tmp_path, *edits), "--out", out)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [f"error: {line}" for line in lines]
    assert not out.exists()  # nothing ran


@pytest.mark.slow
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
@pytest.mark.slow
def test_bad_option_gives_one_line(base, tmp_path, args, line):
    done = cli("simulate", variant(base, tmp_path), *args)
    assert done.returncode == 2 and "Traceback" not in done.stderr
    errors = [text for text in done.stderr.splitlines() if "error" in text]  # after argparse's usage
    assert len(errors) == 1 and line in errors[0]


@pytest.mark.slow
def test_step_not_dividing_the_stop_time_says_where_it_stops(base, tmp_path):
    out = tmp_path / "out.csv"
    done = cli("simulate", variant(base, tmp_path), "--step", "0.3", "--out", out)
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip() == ("warning: step 0.3 s does not divide the span 1 s into whole "
                                   "steps: the run stops at t = 0.9 s after 3 step(s)")
    data = read_csv(out)
    assert np.allclose(data["time"], [0, 0.3, 0.6, 0.9]) and np.allclose(data["int.x"], 0.85 ** np.arange(4))


@pytest.mark.slow
def test_not_an_ssp(tmp_path):
    (tmp_path / "x.ssp").write_text("hello")
    done = cli("simulate", tmp_path / "x.ssp")
    assert done.returncode == 2 and done.stderr.strip() == f"error: {tmp_path / 'x.ssp'}: not an SSP archive (zip)"
    done = cli("simulate", tmp_path / "y.ssp")
    assert done.returncode == 2 and done.stderr.strip() == f"error: system file not found: {tmp_path / 'y.ssp'}"
