"""User-defined metrics of a system campaign: small expressions over the
recorded columns, parsed with `ast` and evaluated by a walk of their tree
(no eval, no exec).

A metric (`parse_metric`) is a number computed from the recorded time
series of one run:

    final(integrator.x)                   # the last value
    max(abs(plant.y - 1))                 # the largest deviation from 1
    settle_time(plant.y, 1.0, 0.02)       # within 1 +- 0.02 from then on
    integral(col("robot.q[1]") ** 2)      # the trapezoid rule over time

Its names are recorded columns: `a.b` (written as in Python, an attribute)
is the column "a.b", `a.b[2]` the column "a.b[2]", `col("any name")` any
column, `time` the time (s). A column is a series; numbers, + - * / **,
unary - and abs() combine series and numbers elementwise; a function of
SERIES reduces a series to a number (t: the time column):

- max(x), min(x), mean(x) (of the samples), rms(x) (sqrt(mean(x**2))),
  initial(x) (the first value), final(x) (the last);
- at(x, t0): x at time t0, linear between samples (nan outside the run);
- integral(x): the trapezoid rule of x over t;
- peak_time(x): the first time x is at its maximum;
- cross_time(x, level): the first time x reaches `level` from its
  initial value, linear between samples (t0 if it starts there, nan if
  it never does);
- settle_time(x, target, band): the first time after which
  |x - target| <= band up to the end (nan if x is outside at the end);
- overshoot(x, target): how far x goes beyond `target`, on the far side
  from its initial value (max(x) - target if x starts at or below target,
  target - min(x) otherwise; 0 if it never does).

A metric must reduce to a number. A pass condition (`parse_condition`) is a
boolean over the metrics (by name) and numbers: comparisons (< <= > >= ==
!=, chained), and, or, not, arithmetic and abs(); a nan metric makes its
comparisons false. Anything else is refused with one line naming the
expression and the reason (`ExpressionError`), when the spec is read,
before any run.
"""
from __future__ import annotations

import ast
import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ExpressionError", "Expression", "SERIES", "MAX_LENGTH", "parse_metric",
           "parse_condition"]

MAX_LENGTH = 1000
"""The longest expression (characters)."""
TIME = "time"
"""The name of the time column."""
SERIES = {"max": 1, "min": 1, "mean": 1, "rms": 1, "initial": 1, "final": 1, "integral": 1,
          "peak_time": 1, "at": 2, "cross_time": 2, "settle_time": 3, "overshoot": 2}
"""The functions of a series (its first argument; the others are numbers) ->
their number of arguments."""
_ARITHMETIC = {ast.Add: np.add, ast.Sub: np.subtract, ast.Mult: np.multiply,
               ast.Div: np.divide, ast.Pow: np.power}
_COMPARE = {ast.Lt: np.less, ast.LtE: np.less_equal, ast.Gt: np.greater,
            ast.GtE: np.greater_equal, ast.Eq: np.equal, ast.NotEq: np.not_equal}
_SYMBOLS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**",
            ast.FloorDiv: "//", ast.Mod: "%", ast.MatMult: "@", ast.BitAnd: "&",
            ast.BitOr: "|", ast.BitXor: "^", ast.LShift: "<<", ast.RShift: ">>"}
_SERIES, _NUMBER, _BOOLEAN = "a time series", "a number", "a boolean"


class ExpressionError(ValueError):
    """An expression that is refused: its text and the reason, on one line."""


@dataclass(frozen=True, eq=False)
class Expression:
    """A checked expression.

    Parameters
    ----------
    text : as written
    tree : its ast.Expression
    names : the columns (a metric) or the metrics (a condition) it reads,
        in order of first use, `time` left out
    """

    text: str
    tree: ast.Expression
    names: tuple

    def value(self, data) -> float:
        """The metric's value on one run's recorded `data` (a structured
        array with `time` and a field per column in `names`), or the
        condition's (1.0 true, 0.0 false) on `data` (metric name -> value)."""
        with np.errstate(all="ignore"):
            return float(_evaluate(self.tree.body, data))


def parse_metric(text) -> Expression:
    """The metric `text`, checked: it reduces recorded columns to a number.

    Parameters
    ----------
    text : the expression

    Raises
    ------
    ExpressionError
        (one line) for anything else than what the module docstring allows
    """
    tree, names = _parse(text)
    kind = _Checker(text, names, columns=True).kind(tree.body)
    if kind != _NUMBER:
        hint = " (reduce it, e.g. final(...) or max(...))" if kind == _SERIES else ""
        raise ExpressionError(f"'{text}': is {kind}, not a number{hint}")
    return Expression(text, tree, tuple(names))


def parse_condition(text, metrics) -> Expression:
    """The pass condition `text`, checked: a boolean over the `metrics`.

    Parameters
    ----------
    text : the expression
    metrics : the names of the metrics it may read

    Raises
    ------
    ExpressionError
        (one line) for anything else than a boolean over them
    """
    tree, names = _parse(text)
    kind = _Checker(text, names, columns=False, known=tuple(metrics)).kind(tree.body)
    if kind != _BOOLEAN:
        raise ExpressionError(f"'{text}': is {kind}, not a boolean (compare, e.g. "
                              f"final_x < 1)")
    return Expression(text, tree, tuple(names))


def _parse(text) -> tuple[ast.Expression, list]:
    """The tree of `text` and an empty list for the names it reads.

    Raises
    ------
    ExpressionError
        for no string, a too long one, or no Python expression
    """
    if not isinstance(text, str):
        raise ExpressionError(f"{text!r:.40}: must be a string holding an expression")
    if not text.strip() or len(text) > MAX_LENGTH:
        raise ExpressionError(f"'{text[:40]}': must hold an expression of at most "
                              f"{MAX_LENGTH} characters")
    try:
        return ast.parse(text.strip(), mode="eval"), []
    except SyntaxError as exc:
        raise ExpressionError(f"'{text}': not an expression ({exc.msg})") from None
    except (RecursionError, MemoryError, ValueError):
        raise ExpressionError(f"'{text[:40]}': nested too deeply") from None


def column_name(node: ast.AST) -> str | None:
    """The column a node names: `a.b.c` "a.b.c", `a.b[2]` "a.b[2]",
    `col("x")` "x"; None if it names none.

    Parameters
    ----------
    node : the node
    """
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id == "col" \
            and len(node.args) == 1 and not node.keywords \
            and isinstance(node.args[0], ast.Constant) and isinstance(node.args[0].value, str):
        return node.args[0].value
    if isinstance(node, ast.Subscript) and isinstance(node.slice, ast.Constant) \
            and type(node.slice.value) is int and isinstance(node.value, ast.Attribute):
        base = column_name(node.value)
        return None if base is None else f"{base}[{node.slice.value}]"
    if isinstance(node, ast.Attribute):
        base = node.value.id if isinstance(node.value, ast.Name) else column_name(node.value)
        return None if base is None or isinstance(node.value, ast.Call) \
            else f"{base}.{node.attr}"
    return None


class _Checker:
    """The kind of each node of an expression (a series, a number, a
    boolean), refusing every node the module docstring does not allow.

    Parameters
    ----------
    text : the expression, named in the error
    names : the list the names read are appended to
    columns : True: names are columns (a metric); False: metrics (a condition)
    known : the metrics a condition may read
    """

    def __init__(self, text: str, names: list, columns: bool, known: tuple = ()):
        self.text, self.names, self.columns, self.known = text, names, columns, known

    def kind(self, node: ast.AST) -> str:
        """The kind of `node`: _SERIES, _NUMBER or _BOOLEAN.

        Raises
        ------
        ExpressionError
            for a node that is not allowed
        """
        column = column_name(node) if self.columns else None
        if column is not None:
            return self._read(column)
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) and not self.columns:
                return _BOOLEAN
            if isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
                return _NUMBER
            return self._refuse(f"{node.value!r:.30} is not a number")
        if isinstance(node, ast.Name):
            return self._name(node.id)
        if isinstance(node, ast.UnaryOp):
            inner = self.kind(node.operand)
            if isinstance(node.op, ast.Not) and not self.columns:
                return self._expect(inner, _BOOLEAN, "not") or _BOOLEAN
            if isinstance(node.op, (ast.USub, ast.UAdd)) and inner != _BOOLEAN:
                return inner
            symbol = {ast.Not: "not", ast.Invert: "~"}.get(type(node.op), "-")
            return self._refuse(f"the operator '{symbol}' is not allowed here")
        if isinstance(node, ast.BinOp):
            if type(node.op) not in _ARITHMETIC:
                return self._refuse(f"the operator {_SYMBOLS.get(type(node.op), '?')!r} is "
                                    f"not allowed (+ - * / ** only)")
            kinds = {self.kind(node.left), self.kind(node.right)}
            if _BOOLEAN in kinds:
                return self._refuse("arithmetic on a boolean")
            return _SERIES if _SERIES in kinds else _NUMBER
        if isinstance(node, ast.Call):
            return self._call(node)
        if isinstance(node, ast.Compare) and not self.columns:
            for part in (node.left, *node.comparators):
                self._expect(self.kind(part), _NUMBER, "a comparison")
            if not all(type(op) in _COMPARE for op in node.ops):
                return self._refuse("only < <= > >= == != compare")
            return _BOOLEAN
        if isinstance(node, ast.BoolOp) and not self.columns:
            for part in node.values:
                self._expect(self.kind(part), _BOOLEAN, "and/or")
            return _BOOLEAN
        if isinstance(node, (ast.Compare, ast.BoolOp)):
            return self._refuse("a comparison is not a metric (pass = \"...\" compares metrics)")
        return self._refuse(f"{type(node).__name__} is not allowed")

    def _read(self, name: str) -> str:
        """The kind of the column `name` (a series), recorded in names."""
        if name != TIME and name not in self.names:
            self.names.append(name)
        return _SERIES

    def _name(self, name: str) -> str:
        """The kind of a bare name: a column or `time` (a metric), a metric
        (a condition)."""
        if self.columns:
            return self._read(name)
        if name not in self.known:
            return self._refuse(f"unknown metric '{name}' (the metrics: "
                                f"{', '.join(self.known) or 'none'})")
        if name not in self.names:
            self.names.append(name)
        return _NUMBER

    def _call(self, node: ast.Call) -> str:
        """The kind of a function call: abs, or a function of SERIES."""
        name = node.func.id if isinstance(node.func, ast.Name) else None
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            return self._refuse(f"{name or 'a call'}() takes plain arguments only")
        if name == "abs" and len(node.args) == 1:
            kind = self.kind(node.args[0])
            return self._expect(kind, (_SERIES, _NUMBER), "abs()") or kind
        if name == "col":
            return self._refuse('col() takes one string, the column\'s name: col("a.b[1]")')
        if name not in SERIES or not self.columns:
            allowed = ", ".join(["abs", *SERIES, "col"]) if self.columns else "abs"
            what = f"the function '{name}'" if name else "this call"
            return self._refuse(f"{what} is not allowed (allowed: {allowed})")
        if len(node.args) != SERIES[name]:
            return self._refuse(f"{name}() takes {SERIES[name]} argument"
                                f"{'s' if SERIES[name] > 1 else ''}, not {len(node.args)}")
        self._expect(self.kind(node.args[0]), _SERIES, f"the first argument of {name}()")
        for arg in node.args[1:]:
            self._expect(self.kind(arg), _NUMBER, f"the later arguments of {name}()")
        return _NUMBER

    def _expect(self, kind: str, wanted, where: str) -> None:
        """Refuse `kind` unless it is (one of) `wanted`; returns None.

        Parameters
        ----------
        kind : the kind found
        wanted : the kind, or a tuple of the kinds, allowed
        where : the place, named in the error

        Raises
        ------
        ExpressionError
            if `kind` is not allowed
        """
        wanted = (wanted,) if isinstance(wanted, str) else wanted
        if kind not in wanted:
            self._refuse(f"{where} takes {' or '.join(wanted)}, not {kind}")

    def _refuse(self, reason: str):
        """Raise the ExpressionError of `reason`."""
        raise ExpressionError(f"'{self.text}': {reason}")


def _evaluate(node: ast.AST, data):
    """The value of a checked node on `data` (arrays by column, or numbers
    by metric name).

    Parameters
    ----------
    node : the node
    data : the run's recorded structured array, or metric -> value
    """
    column = column_name(node) if hasattr(data, "dtype") else None
    if column is not None:
        return np.asarray(data[column], float)
    if isinstance(node, ast.Constant):
        return np.float64(node.value)
    if isinstance(node, ast.Name):
        return np.asarray(data[node.id], float) if hasattr(data, "dtype") \
            else np.float64(data[node.id])
    if isinstance(node, ast.UnaryOp):
        value = _evaluate(node.operand, data)
        return np.logical_not(value) if isinstance(node.op, ast.Not) else \
            -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp):
        return _ARITHMETIC[type(node.op)](_evaluate(node.left, data), _evaluate(node.right, data))
    if isinstance(node, ast.Compare):
        left, truth = _evaluate(node.left, data), True
        for op, part in zip(node.ops, node.comparators):
            right = _evaluate(part, data)
            truth = truth and bool(_COMPARE[type(op)](left, right))
            left = right
        return truth
    if isinstance(node, ast.BoolOp):
        values = (bool(_evaluate(part, data)) for part in node.values)
        return all(values) if isinstance(node.op, ast.And) else any(values)
    args = [_evaluate(a, data) for a in node.args]
    if node.func.id == "abs":
        return np.abs(args[0])
    time = np.asarray(data[TIME], float)
    return _series(node.func.id, np.broadcast_to(args[0], time.shape), time, *args[1:])


def _series(name: str, x: np.ndarray, t: np.ndarray, *numbers) -> float:
    """The function `name` of SERIES of the series x(t).

    Parameters
    ----------
    name : the function
    x : its values, one per recorded time
    t : the recorded times, s
    numbers : its further arguments
    """
    if not len(t):
        return math.nan
    if name in ("max", "min", "mean", "initial", "final"):
        return float({"max": np.max, "min": np.min, "mean": np.mean,
                      "initial": lambda v: v[0], "final": lambda v: v[-1]}[name](x))
    if name == "rms":
        return float(np.sqrt(np.mean(x * x)))
    if name == "integral":
        return float(np.trapezoid(x, t))
    if name == "peak_time":
        return float(t[int(np.argmax(x))])
    if name == "at":
        (when,) = numbers
        return float(np.interp(when, t, x)) if t[0] <= when <= t[-1] else math.nan
    if name == "cross_time":
        return _cross_time(x, t, float(numbers[0]))
    if name == "settle_time":
        target, band = map(float, numbers)
        outside = np.flatnonzero(~(np.abs(x - target) <= band))
        if not len(outside):
            return float(t[0])
        return math.nan if outside[-1] == len(x) - 1 else float(t[outside[-1] + 1])
    target = float(numbers[0])
    beyond = np.max(x) - target if x[0] <= target else target - np.min(x)
    return float(max(beyond, 0.0))


def _cross_time(x: np.ndarray, t: np.ndarray, level: float) -> float:
    """The first time x(t) reaches `level` from its initial value, linear
    between samples; t[0] if it starts there, nan if it never does.

    Parameters
    ----------
    x : the values
    t : the times, s
    level : the level
    """
    side = np.sign(x - level)
    if side[0] == 0:
        return float(t[0])
    reached = np.flatnonzero(side != side[0])
    if not len(reached):
        return math.nan
    k = reached[0]
    return float(t[k - 1] + (level - x[k - 1]) * (t[k] - t[k - 1]) / (x[k] - x[k - 1]))
