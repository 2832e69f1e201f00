"""`run`'s verdict on the runs issue #20 names, against what an independent
check of the paper's loop found (the issue's figures): from q(0) = (-3, -3,
0) m the paper's gains let ||s|| grow to about 67 within 20 s (diverged,
exit 3), k1 = 100 reaches in about 1.98 s (converged); from q(0) = (3, 0,
0) m the loop settles only after about 17 s (not converged over 10 s,
converged over 20 s). The verdict is in the record, the summary and the
warning line."""
import json

import numpy as np
import pytest

from mgsta_cosim.cosim import read_csv
from mgsta_cosim.study import metrics

pytestmark = pytest.mark.slow     # 20 s runs of the native loop, with their figures

FAR = ("--set", "robot.q0[1]=-3", "--set", "robot.q0[2]=-3")


def run(cli, models, tmp_path, *args):
    """`run` of the native loop into tmp_path named `v`: (Done, record, summary, ||s||(t))."""
    done = cli("run", "--models", models, "--out", tmp_path, "--fmus", "native", "--name", "v",
               *args)
    record = json.loads((tmp_path / "v.json").read_text())
    summary = (tmp_path / "v_summary.txt").read_text().splitlines()
    return done, record, summary, metrics.sliding_norm(read_csv(tmp_path / "v.csv"))


def test_the_paper_gains_diverge_from_three_metres_away(cli, models, tmp_path):
    done, record, summary, s = run(cli, models, tmp_path, *FAR, "--stop-time", 20)
    assert done.returncode == 3, done.stderr
    assert record["status"] == "diverged" and record["reason"].startswith("||s|| is growing")
    assert summary[1] == f"verdict: diverged ({record['reason']})"
    assert f"warning: the run's verdict is diverged: {record['reason']}" in done.stderr
    assert 50 < s.max() < 90                                          # ~67 (the issue)
    assert (tmp_path / "v_sliding.png").is_file()                     # every file written


def test_k1_100_converges_from_three_metres_away(cli, models, tmp_path):
    done, record, summary, s = run(cli, models, tmp_path, *FAR, "--stop-time", 20,
                                   "--set", "controller.k1=100")
    assert done.returncode == 0, done.stderr
    assert record["status"] == "converged" and "warning" not in done.stderr
    reached = record["metrics"]["reaching time (s)"]
    assert reached == pytest.approx(1.98, abs=0.05)                   # 1.98 s (the issue)
    t = np.arange(len(s)) * 1e-3
    assert s[t >= reached].max() < 1e-2 <= s[t < reached].max()       # the last entry
    assert summary[1].startswith("verdict: converged (||s|| < 0.01 from t = ")


def test_three_metres_ahead_settles_only_after_ten_seconds(cli, models, tmp_path):
    done, record, summary, s = run(cli, models, tmp_path, "--set", "robot.q0[1]=3")
    assert done.returncode == 0, done.stderr
    assert record["status"] == "not converged" and s[-1] > 1e-2
    assert record["metrics"]["reaching time (s)"] is None
    assert summary[1].startswith("verdict: not converged (||s|| did not settle below 0.01")
    assert "warning: the run's verdict is not converged" in done.stderr
    done, record, _, _ = run(cli, models, tmp_path, "--set", "robot.q0[1]=3", "--stop-time", 20)
    assert done.returncode == 0 and record["status"] == "converged"
    assert 10 < record["metrics"]["reaching time (s)"] < 18          # ~17 s (the issue)
