"""The run summary (issue #9, item 18; issue #20, item 4): a reaching time
not reached shows as 'not reached', never nan; the floor starts after the
plant's events; the verdict's line."""
import numpy as np

from mgsta_cosim.study import metrics


def table(s_norm):
    """A run table of len(s_norm) rows at 1 ms whose ||s|| is s_norm (s along e1)."""
    names = (["time"] + [f"controller.s[{i}]" for i in (1, 2, 3)])
    data = np.zeros(len(s_norm), dtype=[(n, "f8") for n in names])
    data["time"] = np.arange(len(s_norm)) * 1e-3
    data["controller.s[1]"] = s_norm
    return data


def test_a_reaching_time_never_reached_shows_as_not_reached():
    values = {"reaching time (s)": float("nan"), "steady sup ||s||": 2.0}
    text = metrics.format_summary(values, "Summary")
    assert "not reached" in text.splitlines()[2] and "nan" not in text
    assert text.splitlines()[3].endswith("2")


def full_table(s_norm):
    """table(s_norm) with the columns summary reads (nu, q, q_d) at zero."""
    names = list(table(s_norm).dtype.names) + [f"controller.nu[{i}]" for i in (1, 2, 3, 4)] \
        + [f"{v}[{i}]" for v in ("robot.q", "reference.qd") for i in (1, 2, 3)]
    data = np.zeros(len(s_norm), dtype=[(n, "f8") for n in names])
    for name in table(s_norm).dtype.names:
        data[name] = table(s_norm)[name]
    return data


def test_the_floor_leaves_out_a_late_event_and_the_steady_sup_does_not():
    """10 s of ||s|| = 1e-3 with a payload's transient of 0.5 over 6-6.5 s:
    steady sup ||s|| (last half) is the transient's 0.5, the floor (from
    the event + 2 s) is 1e-3."""
    t = np.arange(10001) * 1e-3
    s = np.where((t >= 6.0) & (t < 6.5), 0.5, 1e-3)
    values = metrics.summary(full_table(s), 1.0, events=[6.0])
    assert values["steady sup ||s||"] == 0.5 and values[metrics.FLOOR] == 1e-3
    assert metrics.summary(full_table(s), 1.0)[metrics.FLOOR] == 0.5      # no event: the last half
    late = metrics.summary(full_table(s), 1.0, events=[9.5])             # window from 11.5 s
    assert np.isnan(late[metrics.FLOOR])
    assert "too late" in metrics.format_summary(late, "Summary")


def test_the_verdict_of_a_table_and_its_line_in_the_summary():
    growing = table(np.logspace(0, 18, 11))
    judged = metrics.run_verdict(growing)
    assert judged.status == "diverged"
    assert np.isnan(metrics.reaching_time(growing["time"], np.logspace(0, 18, 11)))
    text = metrics.format_summary({"steady sup ||s||": 2.0}, "Summary", judged)
    assert text.splitlines()[1] == f"verdict: diverged ({judged.reason})"
    assert metrics.run_verdict(table(np.logspace(0, -6, 11))).status == "converged"
