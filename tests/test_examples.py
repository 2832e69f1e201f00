"""examples/paper_study.ipynb cannot rot: it is executed here with the
session's FMUs, in a temporary copy, on a kernel of this interpreter; what
it prints is checked against study.run and metrics computed here, its
FMU-alone comparison against a bound derived from FMPy's step rounding, and
the outputs stored in the committed file (what GitHub shows) against the
same fresh results."""
import json
import re
import shutil
import sys
from pathlib import Path

import nbformat
import numpy as np
import pytest
from nbclient import NotebookClient

from mgsta_cosim import study
from mgsta_cosim.equations.mgsta import ControllerParameters
from mgsta_cosim.equations.robot import wheel_pinv
from mgsta_cosim.study import metrics

pytestmark = pytest.mark.slow  # every test here needs the executed notebook (module fixture)

NOTEBOOK = Path(__file__).resolve().parents[1] / "examples" / "paper_study.ipynb"
KERNEL = "mgsta-cosim-tests"
K1 = 60.0          # the notebook's changed gain
STOP, STEP = 10.0, 1e-3
PHYSICAL = ["reaching time (s)", "steady sup ||s||", "floor sup ||s||", "max |q - q_d| last half",
            "max |nu| (V)", "chattering index (V/s)"]
PRINTED = 1e-5     # relative: the notebook prints 6 significant digits
PLOTS = ["plot-s", "plot-q", "plot-nu", "gain-overlay", "plot-package", "fmpy-plot"]
MAX_BYTES = 1_500_000
MACHINE_PATHS = ("/tmp/", "/home/", "/root/", "/work/", "/Users/", "C:\\")
EPS = np.finfo(float).eps


def kernel_spec(folder: Path) -> Path:
    """A Jupyter data folder under `folder` with kernel KERNEL: this
    interpreter's ipykernel, whatever kernels the machine has."""
    spec = folder / "kernels" / KERNEL
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
        "display_name": "mgsta-cosim tests", "language": "python"}))
    return folder


def snapshot(folder: Path) -> dict:
    """File name -> (size, mtime in ns) of every file in `folder`."""
    return {p.name: (p.stat().st_size, p.stat().st_mtime_ns) for p in folder.iterdir()}


@pytest.fixture(scope="module")
def executed(models, tmp_path_factory):
    """The notebook executed in a temporary copy (examples/ under a temporary
    root) with MGSTA_COSIM_MODELS at the session's FMUs; returns the
    executed notebook, its folder and the models folder before and after."""
    root = tmp_path_factory.mktemp("notebook")
    work = root / "examples"
    work.mkdir()
    shutil.copy(NOTEBOOK, work)
    notebook = nbformat.read(work / NOTEBOOK.name, as_version=4)
    before = snapshot(models)
    with pytest.MonkeyPatch.context() as env:
        env.setenv("MGSTA_COSIM_MODELS", str(models))
        env.setenv("JUPYTER_PATH", str(kernel_spec(root / "jupyter")))
        env.setenv("JUPYTER_RUNTIME_DIR", str(root / "runtime"))
        env.setenv("IPYTHONDIR", str(root / "ipython"))
        NotebookClient(notebook, timeout=600, kernel_name=KERNEL,
                       resources={"metadata": {"path": str(work)}}).execute()
    return notebook, work, before, snapshot(models)


@pytest.fixture(scope="module")
def fresh(models):
    """The paper run and the k1 = K1 run, computed here with study.run."""
    paper = study.run(models, "paper", STOP, STEP, fmus="native")
    stiffer = study.run(models, "paper", STOP, STEP, fmus="native",
                        start_values={"controller.k1": K1})
    return paper, stiffer


def cell(notebook, tag: str):
    """The one code cell of `notebook` tagged `tag`."""
    cells = [c for c in notebook.cells if tag in c.metadata.get("tags", [])]
    assert len(cells) == 1, f"{len(cells)} cells tagged {tag}"
    return cells[0]


def printed(notebook, tag: str) -> str:
    """What the cell tagged `tag` printed (its stream outputs)."""
    return "".join(o.text for o in cell(notebook, tag).outputs if o.output_type == "stream")


def table_rows(text: str) -> dict[str, list[str]]:
    """Lines of a text table, first cell -> the other cells (split on 2+ spaces)."""
    rows = [re.split(r"\s{2,}", line.strip()) for line in text.splitlines()]
    return {row[0]: row[1:] for row in rows if len(row) > 1}


def v_bound(run: study.StudyRun) -> np.ndarray:
    """Per row, a bound on |v_FMPy - v_loop| (each component) when FMPy
    steps from t_k = k h to (k+1) h with the step (k+1) h - k h instead of
    h (s): v_k+1 = v_k + h r_k with the same rate r_k (same inputs), so the
    runs differ by the sum of |step - h| |r_k| plus each step's rounding,
    eps (|h r_k| + |v_k+1|)."""
    v = study.vectors(run.data, "controller.v", 3)
    k = np.arange(len(v) - 1, dtype=float)
    dh = np.abs(((k + 1) * STEP - k * STEP) - STEP)[:, None]
    hr = np.abs(np.diff(v, axis=0))
    per_step = dh * hr / STEP + EPS * (hr + np.abs(v[1:]))
    return 1.01 * np.vstack([np.zeros(3), np.cumsum(per_step, axis=0)])


def nu_bound(run: study.StudyRun) -> float:
    """A bound on max |nu_FMPy - nu_loop| (V): nu = E^+ (-k1 phi1(s) + b
    G0(q)^-1 v) with the same s and q, so the difference is b E^+ G0^-1
    times that of v (||G0^-1|| = r_an / (k_an r_en) max M_n, R(theta) being
    a rotation) plus the rounding of the two evaluations, 32 eps ||E^+||
    (max ||u|| + b ||G0^-1|| max ||v||)."""
    par = ControllerParameters()
    e_plus = np.linalg.norm(wheel_pinv(par.L, par.r), 2)
    g0_inv = par.ran / (par.kan * par.ren) * max(par.Mn)
    v = study.vectors(run.data, "controller.v", 3)
    u = study.vectors(run.data, "controller.u", 3)
    drift = np.linalg.norm(v_bound(run), axis=1).max()
    scale = np.linalg.norm(u, axis=1).max() + par.b * g0_inv * np.linalg.norm(v, axis=1).max()
    return par.b * e_plus * g0_inv * drift + 32 * EPS * e_plus * scale


def check_results(notebook, fresh) -> None:
    """What `notebook` printed equals the runs of `fresh` (paper, k1 = K1)."""
    paper, stiffer = fresh
    expected = [metrics.summary(r.data, r.wall_time) for r in fresh]
    summary = table_rows(printed(notebook, "paper-summary"))
    for key in PHYSICAL + ["simulated time (s)"]:
        assert float(summary[key][0]) == pytest.approx(expected[0][key], rel=PRINTED), key
    gains = table_rows(printed(notebook, "gain-table"))
    assert gains["metric"] == ["k1 = 42 (paper)", f"k1 = {K1:g}"]
    for key in PHYSICAL:
        assert [float(x) for x in gains[key]] == pytest.approx(
            [expected[0][key], expected[1][key]], rel=PRINTED), key
    alone = printed(notebook, "fmpy-compare")
    dv = float(re.search(r"max \|v_FMPy - v_loop\| += (\S+)", alone).group(1))
    dnu = float(re.search(r"max \|nu_FMPy - nu_loop\| += (\S+) V", alone).group(1))
    assert dv <= v_bound(paper).max()
    assert dnu <= nu_bound(paper)


def test_the_notebook_runs_without_error_and_writes_nothing(executed):
    notebook, work, before, after = executed
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1))
    assert not [o for c in code for o in c.outputs if o.output_type == "error"]
    assert sorted(p.name for p in work.iterdir()) == [NOTEBOOK.name]
    assert after == before   # the FMUs were there: nothing built, nothing touched


def test_the_notebook_prints_the_results_of_study_run(executed, fresh):
    check_results(executed[0], fresh)


def test_the_notebook_compares_the_gains_as_its_text_says(executed):
    """Its table shows what its text claims: k1 = 60 reaches sooner, with a
    higher floor and more chattering."""
    gains = table_rows(printed(executed[0], "gain-table"))
    paper, stiffer = ({key: float(values[i]) for key, values in gains.items() if key in PHYSICAL}
                      for i in (0, 1))
    assert stiffer["reaching time (s)"] < paper["reaching time (s)"]
    assert stiffer["steady sup ||s||"] > paper["steady sup ||s||"]
    assert stiffer["chattering index (V/s)"] > paper["chattering index (V/s)"]


def test_the_notebook_shows_its_figures(executed):
    for tag in PLOTS:
        images = [o for o in cell(executed[0], tag).outputs if "image/png" in o.get("data", {})]
        assert len(images) == 1, tag


def test_the_committed_notebook_holds_fresh_outputs(fresh):
    """The stored outputs, which GitHub renders, are those of the current
    code, every cell executed in order, small and free of local paths."""
    assert NOTEBOOK.stat().st_size < MAX_BYTES
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    code = [c for c in notebook.cells if c.cell_type == "code"]
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1))
    assert not [o for c in code for o in c.outputs if o.output_type == "error"]
    for tag in PLOTS:
        assert any("image/png" in o.get("data", {}) for o in cell(notebook, tag).outputs), tag
    check_results(notebook, fresh)
    outputs = json.dumps([c.outputs for c in code])
    assert not [p for p in MACHINE_PATHS if p in outputs]
