"""The region of attraction of a campaign over initial states (issue #20,
item 2): which sampled parameters are initial states, the panels, the
points by status and the summary's lines, on a table made by hand; the
figure and the summary of a real campaign."""
import numpy as np

from mgsta_cosim.campaign import region
from mgsta_cosim.campaign.results import summary_text, write_figures

ROWS = [{"id": 0, "robot.q0[1]": 0.5, "robot.q0[3]": -0.2, "robot.m1": 2.8, "status": "converged"},
        {"id": 1, "robot.q0[1]": -3.0, "robot.q0[3]": 1.0, "robot.m1": 2.9, "status": "diverged"},
        {"id": 2, "robot.q0[1]": 2.0, "robot.q0[3]": 3.0, "robot.m1": 2.7, "status": "diverged"},
        {"id": 3, "robot.q0[1]": -1.5, "robot.q0[3]": 0.1, "robot.m1": 2.6, "status": "converged"},
        {"id": 4, "robot.q0[1]": 4.0, "robot.q0[3]": 0.0, "robot.m1": 2.6, "status": "not converged"}]


def test_the_initial_states_are_q0_dq0_and_v0_entries():
    names = ["robot.m1", "robot.dq0[2]", "controller.v0[1]", "robot.q0[3]", "controller.k1",
             "robot.q0x"]
    assert region.initial_states(names) == ["robot.dq0[2]", "controller.v0[1]", "robot.q0[3]"]


def test_the_panels_put_x0_theta0_first_and_need_two_states():
    assert region.region_axes(["robot.m1", "robot.q0[1]"]) == []
    assert region.region_axes(["robot.q0[1]", "robot.q0[2]", "robot.q0[3]", "robot.dq0[1]"]) == [
        ("robot.q0[1]", "robot.q0[3]"), ("robot.q0[1]", "robot.q0[2]"), ("robot.q0[2]", "robot.q0[3]")]


def test_the_points_of_a_panel_by_status():
    points = region.region_points(ROWS, "robot.q0[1]", "robot.q0[3]")
    assert list(points) == ["converged", "diverged", "not converged"]
    assert np.array_equal(points["converged"][0], [0.5, -1.5])
    assert np.array_equal(points["diverged"][1], [1.0, 3.0])
    assert np.array_equal(points["not converged"][0], [4.0])


def test_the_distance_is_the_norm_of_the_position_offsets():
    rows = [{"robot.q0[1]": 3.0, "robot.q0[2]": -4.0, "robot.q0[3]": 9.0, "robot.dq0[1]": 1.0}]
    label, far = region.distance(rows, ["robot.q0[1]", "robot.q0[2]", "robot.q0[3]"])
    assert label == "||(robot.q0[1], robot.q0[2])||" and far.tolist() == [5.0]
    label, far = region.distance(rows, ["robot.dq0[1]", "robot.q0[3]"])   # no position: the first
    assert label == "|robot.dq0[1]|" and far.tolist() == [1.0]


def test_the_summary_gives_the_verdicts_by_distance():
    """|x0| of ROWS: 0.5, 3, 2, 1.5, 4 in five bins of 0.8 m up to 4 m."""
    assert region.region_lines(ROWS, ["robot.m1", "robot.q0[1]", "robot.q0[3]"]) == [
        "by |robot.q0[1]|:",
        "  0 to 0.8: 1 runs, 100 % converged (converged 1)",
        "  0.8 to 1.6: 1 runs, 100 % converged (converged 1)",
        "  1.6 to 2.4: 1 runs, 0 % converged (diverged 1)",
        "  2.4 to 3.2: 1 runs, 0 % converged (diverged 1)",
        "  3.2 to 4: 1 runs, 0 % converged (not converged 1)",
        "the nearest diverged run: |robot.q0[1]| = 2 (id 2)",
        "the farthest converged run: |robot.q0[1]| = 1.5 (id 3)"]
    assert region.region_lines(ROWS[:1], ["robot.q0[1]"], bins=1)[-2:] == [
        "the nearest diverged run: none", "the farthest converged run: |robot.q0[1]| = 0.5 (id 0)"]
    assert region.region_lines(ROWS, ["robot.m1"]) == []


def test_the_figure_is_drawn_with_initial_states_and_removed_without(tmp_path):
    rows = [{**r, "pass": r["status"] == "converged", "seed": 0, "message": "",
             **{m: 1.0 for m in ("reaching_time", "steady_s", "floor_s", "tracking_error",
                                 "max_nu", "chattering")}} for r in ROWS]
    envelope = {r["id"]: np.ones(11) for r in rows}
    paths = write_figures(tmp_path, rows, envelope, ["robot.q0[1]", "robot.q0[3]"])
    assert tmp_path / region.REGION in paths and (tmp_path / region.REGION).stat().st_size > 1000
    text = summary_text(rows, ["robot.q0[1]", "robot.q0[3]"], {})
    assert "region of attraction: the verdicts by distance from the origin\nby |robot.q0[1]|:\n" \
           "  0 to 0.8: 1 runs, 100 % converged (converged 1)\n" in text
    paths = write_figures(tmp_path, rows, envelope, ["robot.m1"])
    assert tmp_path / region.REGION not in paths and not (tmp_path / region.REGION).exists()
