"""Initial states are sampled like any parameter (issue #20, item 2): a
campaign over the plant's q0, dq0 and the controller's v0 gives the same
rows on the Python and the native twins, each row that of study.run with
its values, whose first recorded row starts at those values."""
import itertools

import pytest

from mgsta_cosim import study
from mgsta_cosim.campaign import campaign, parse_spec
from mgsta_cosim.campaign.spec import METRICS
from mgsta_cosim.study import metrics

pytestmark = pytest.mark.slow   # 8 runs on each twin, the pythonfmu ones included

STOP = 0.1
STATES = {"robot.q0[1]": [0.0, 0.5], "robot.dq0[3]": [0.0, 0.3], "controller.v0[2]": [0.0, 0.2]}
RECORDED = {"robot.q0[1]": "robot.q[1]", "robot.dq0[3]": "robot.dq[3]",
            "controller.v0[2]": "controller.v[2]"}


def spec(fmus):
    return parse_spec({"stop_time": STOP, "step": 1e-3, "method": "grid", "fmus": fmus,
                       "parameters": {k: {"choices": v} for k, v in STATES.items()}})


@pytest.fixture(scope="module")
def tables(models):
    return {fmus: campaign(spec(fmus), workers=2, models=models) for fmus in ("native", "python")}


def test_the_twins_give_the_same_rows(tables):
    native, python = tables["native"], tables["python"]
    def kept(rows):    # repr: bit for bit, a nan equal to a nan
        return repr([{k: r[k] for k in (*STATES, *METRICS, "status")} for r in rows])
    assert kept(native) == kept(python)
    assert {tuple(r[k] for k in STATES) for r in native} == set(itertools.product(*STATES.values()))


def test_each_row_is_the_run_from_its_initial_state(tables, models):
    for row in tables["native"]:
        values = {k: row[k] for k in STATES}
        again = study.run(models, "paper", STOP, 1e-3, values, fmus="native")
        assert again.data[0][[RECORDED[k] for k in STATES]].tolist() == tuple(values.values())
        expected = metrics.summary(again.data, again.wall_time)
        assert row["tracking_error"] == expected["max |q - q_d| last half"]
        assert row["steady_s"] == expected["steady sup ||s||"]
    assert len({r["tracking_error"] for r in tables["native"]}) == 8     # each state counts
