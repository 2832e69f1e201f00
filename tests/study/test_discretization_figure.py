"""The discretization figure (study.discretization.draw, docs/img/discretization.png):
each law's ||s|| and nu_1 drawn, implicit wide beneath implicit-d so both show
where they coincide."""
from types import SimpleNamespace

import numpy as np
from matplotlib.colors import to_rgba

from mgsta_cosim.study import discretization

NAMES = ["time", *(f"controller.s[{i}]" for i in (1, 2, 3)), "controller.nu[1]"]


def runs():
    """{(scenario, code): run} with closed forms; implicit and implicit-d the same."""
    t = np.arange(10001) * 1e-3
    made = {}
    for scenario in ("matched-disturbed", "disturbed"):
        for code in discretization.DISCRETIZATIONS:
            data = np.zeros(len(t), dtype=[(n, "f8") for n in NAMES])
            rate = 1.0 if code == discretization.implicit.EXPLICIT else 2.0
            data["time"], data["controller.s[1]"] = t, np.exp(-rate * t)
            data["controller.nu[1]"] = np.sin(rate * t)
            made[scenario, code] = SimpleNamespace(data=data)
    return made


def test_implicit_is_drawn_beneath_implicit_d_and_both_show():
    given = runs()
    figure = discretization.draw(given)
    for row, scenario in enumerate(("matched-disturbed", "disturbed")):
        left, right = figure.axes[2 * row], figure.axes[2 * row + 1]
        lines = {line.get_label(): line for line in left.get_lines()}
        assert set(lines) == set(discretization.DISCRETIZATIONS.values())
        for code, name in discretization.DISCRETIZATIONS.items():
            data = given[scenario, code].data
            assert np.array_equal(lines[name].get_ydata(), data["controller.s[1]"])
            zoom = [line for line in right.get_lines() if line.get_label() == name][0]
            assert np.array_equal(zoom.get_xdata(), data["time"][(data["time"] >= 8.0)
                                                                 & (data["time"] <= 8.03)])
        below, above = lines["implicit"], lines["implicit-d"]
        assert np.array_equal(below.get_ydata(), above.get_ydata())  # they coincide here
        assert below.get_zorder() < above.get_zorder()
        assert below.get_linewidth() > 2 * above.get_linewidth()
        assert above.get_linestyle() == "--" and below.get_linestyle() == "-"
        assert len({to_rgba(line.get_color()) for line in lines.values()}) == 3
        assert left.get_yscale() == "log"
