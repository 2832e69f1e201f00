"""The metric expressions of a system campaign (campaign/expressions.py):
each function against its closed form on series whose values are known,
the ways of naming a column, the pass conditions, and the refusals (one
line naming the expression and the reason)."""
import math

import numpy as np
import pytest

from mgsta_cosim.campaign.expressions import ExpressionError, parse_condition, parse_metric

H = 0.01
T = np.arange(201) * H   # 0 .. 2 s


def data(**columns):
    """A recorded run: time T and the given columns (name with dots allowed
    through a dict)."""
    table = {"time": T, **columns}
    array = np.zeros(len(T), dtype=[(name, float) for name in table])
    for name, values in table.items():
        array[name] = values
    return array


RAMP = {"p.x": 0.5 + 1.5 * T, "p.e": np.exp(-T), "p.v[2]": np.sin(np.pi * T)}


@pytest.mark.parametrize("text, expected", [
    ("final(p.x)", 0.5 + 1.5 * 2.0),
    ("initial(p.x)", 0.5),
    ("max(p.x) - min(p.x)", 3.0),
    ("mean(p.x)", 0.5 + 1.5 * 1.0),                 # a ramp's samples average its midpoint
    ("integral(p.x)", 0.5 * 2 + 0.75 * 4),           # the trapezoid rule is exact on a line
    ("at(p.x, 1.234)", 0.5 + 1.5 * 1.234),           # linear between samples
    ("at(p.x, 2.5)", math.nan),                      # after the run
    ("cross_time(p.x, 2.0)", 1.0),                   # 0.5 + 1.5 t = 2
    ("cross_time(p.x, 0.5)", 0.0),                   # starts there
    ("cross_time(p.x, 9)", math.nan),                # never
    ("overshoot(p.x, 3)", 0.5),                      # rises to 3.5
    ("overshoot(-p.x, -3)", 0.5),                    # falls to -3.5
    ("overshoot(p.x, 4)", 0.0),
    ("peak_time(col(\"p.v[2]\"))", 0.5),             # sin(pi t) peaks at t = 1/2
    ("peak_time(p.v[2])", 0.5),
    ("rms(p.v[2])", math.sqrt(0.5 * (1 - 1 / 201))),  # mean of sin^2 over 200 steps of a period
    ("max(abs(p.x - 2))", 1.5),
    ("-final(time) ** 2 / 4 + 3 * 2", 5.0),
])
def test_each_function_gives_its_closed_form(text, expected):
    value = parse_metric(text).value(data(**RAMP))
    if math.isnan(expected):
        assert math.isnan(value)
    else:
        assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_settle_time_is_the_first_sample_from_which_the_band_holds():
    """exp(-t) within 0.2 of 0 from t = ln 5 on: the first sample at or after it;
    a series outside the band at the end never settles; one inside throughout at t0."""
    run = data(**RAMP)
    first = math.ceil(math.log(5) / H) * H
    assert parse_metric("settle_time(p.e, 0, 0.2)").value(run) == pytest.approx(first, abs=1e-12)
    assert math.isnan(parse_metric("settle_time(p.x, 0, 0.1)").value(run))
    assert parse_metric("settle_time(p.e, 0.5, 0.5)").value(run) == 0.0
    # |sin(pi t)| <= 0.5 again only from t = 11/6 s (and not between 1/6 and 5/6, 7/6 and 11/6)
    settle = parse_metric("settle_time(p.v[2], 0, 0.5)").value(run)
    assert settle == pytest.approx(math.ceil(11 / 6 / H - 1e-9) * H, abs=1e-12)


def test_a_metric_names_the_columns_it_reads_once_in_order():
    metric = parse_metric("final(p.x) + max(col('p.v[2]')) - min(p.x) + final(time)")
    assert metric.names == ("p.x", "p.v[2]")
    assert metric.value(data(**RAMP)) == pytest.approx(3.5 + 1 - 0.5 + 2.0)


def test_a_condition_combines_the_metrics_and_a_nan_fails_its_comparisons():
    condition = parse_condition("a < 2 and not b >= 1 or 0 < a <= 3 == c", ["a", "b", "c"])
    assert condition.names == ("a", "b", "c")
    assert condition.value({"a": 1.0, "b": 0.0, "c": 0.0}) == 1.0          # first clause
    assert condition.value({"a": 2.5, "b": 0.0, "c": 3.0}) == 1.0          # chained clause
    assert condition.value({"a": 2.5, "b": 0.0, "c": 4.0}) == 0.0
    assert condition.value({"a": math.nan, "b": 0.0, "c": 3.0}) == 0.0
    assert parse_condition("abs(a - 1) < 1e-3", ["a"]).value({"a": 1.0005}) == 1.0


@pytest.mark.parametrize("text, reason", [
    ("p.x", "is a time series, not a number (reduce it"),
    ("final(p.x) < 2", "a comparison is not a metric"),
    ("__import__('os')", "the function '__import__' is not allowed"),
    ("__import__('os').system('true')", "this call is not allowed"),
    ("open('f')", "the function 'open' is not allowed"),
    ("lambda: 1", "Lambda is not allowed"),
    ("[p.x for p in q]", "ListComp is not allowed"),
    ("final(p.x)[0]", "Subscript is not allowed"),
    ("final(p.x).real", "Attribute is not allowed"),
    ("final(1)", "the first argument of final() takes a time series, not a number"),
    ("at(p.x, p.x)", "the later arguments of at() takes a number, not a time series"),
    ("max(p.x, 2)", "max() takes 1 argument, not 2"),
    ("settle_time(p.x, 1)", "settle_time() takes 3 arguments, not 2"),
    ("final(x=p.x)", "final() takes plain arguments only"),
    ("col(1)", "col() takes one string"),
    ("'text'", "'text' is not a number"),
    ("not final(p.x)", "the operator 'not' is not allowed"),
    ("final(p.x) // 2", "the operator '//' is not allowed"),
    ("final(p.x) if 1 else 0", "IfExp is not allowed"),
    ("final(p.x", "not an expression"),
    ("", "must hold an expression"),
    ("1 + " * 400 + "1", "at most 1000 characters"),
])
def test_a_metric_is_refused_in_one_line_naming_it_and_why(text, reason):
    with pytest.raises(ExpressionError) as caught:
        parse_metric(text)
    message = str(caught.value)
    assert reason in message and "\n" not in message
    assert message.startswith(f"'{text[:40]}")


@pytest.mark.parametrize("text, reason", [
    ("a", "is a number, not a boolean"),
    ("a < d", "unknown metric 'd' (the metrics: a, b)"),
    ("final(a) > 1", "the function 'final' is not allowed (allowed: abs)"),
    ("p.x > 1", "Attribute is not allowed"),
    ("(a < 1) + 1 > 0", "arithmetic on a boolean"),
    ("a < 1 and b", "and/or takes a boolean, not a number"),
    ("a in b", "only < <= > >= == != compare"),
])
def test_a_condition_is_refused_in_one_line_naming_it_and_why(text, reason):
    with pytest.raises(ExpressionError, match=None) as caught:
        parse_condition(text, ["a", "b"])
    assert reason in str(caught.value) and str(caught.value).startswith(f"'{text}'")


def test_a_non_string_expression_is_refused():
    with pytest.raises(ExpressionError, match="must be a string"):
        parse_metric(3)
