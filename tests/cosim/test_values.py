"""Values (issue #9, items 9-11): an Integer start value or table cell is
finite, whole and within int32 (never wrapped by ctypes); a start value for
a connected input is refused; input tables say what is wrong with them,
one line each."""
import math
import zipfile

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, CoSimulationError, InputTable, simulate
from mgsta_cosim.cosim.values import INT32, is_int32, parse_double, parse_int, parse_number

RANGE = "a whole number in [-2147483648, 2147483647]"


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


def refusal(components, connections=(), **options):
    with pytest.raises(CoSimulationError) as info:
        simulate(components, list(connections), 0.3, 0.1, **options)
    assert info.value.result is None  # refused before anything ran
    return str(info.value).splitlines()


# --- the grammar and the range ---------------------------------------------------------------

def test_int32_is_the_range_of_an_fmi2_integer():
    assert INT32 == (-2**31, 2**31 - 1)
    assert all(is_int32(v) for v in (0, -2**31, 2**31 - 1, 3.0, np.int64(7), np.float64(-2.0)))
    assert not any(is_int32(v) for v in (2**31, -2**31 - 1, 4294967297, 1e300, math.inf,
                                         -math.inf, math.nan, 2.5, True, "3", None))


def test_numbers_from_text_follow_their_grammar():
    assert parse_number("4294967297") == 4294967297 and type(parse_number("12")) is int
    assert parse_number("1e3") == 1000.0 and parse_number("-.5") == -0.5
    assert math.isinf(parse_number("inf")) and math.isnan(parse_number("NaN"))
    for text in ("1_000", "\u0661", "\uff11", "0x10", "", "1e", "--1", "1 2"):
        with pytest.raises(ValueError):
            parse_number(text)
    assert parse_double("INF") == math.inf and parse_int(" 12 ") == 12
    for text in ("inf", "1_0"):
        with pytest.raises(ValueError):
            parse_double(text)


# --- Integer start values ----------------------------------------------------------------------

@pytest.mark.parametrize("value", [4294967297, 2**31, -2**31 - 1, 1e300, math.inf, -math.inf,
                                   math.nan, 2.5, True, 10**400])
def test_an_integer_start_value_that_does_not_fit_is_refused(fmus, value):
    lines = refusal([Component("f", fmus["Faulty"], {"fail_status": value})])
    assert lines == [f"f.fail_status is Integer, cannot be set to {value!r} (it must be {RANGE})"]


def test_a_huge_integer_for_a_real_is_refused(fmus):
    lines = refusal([Component("g", fmus["Gain"], {"k": 10**400})])
    assert lines == [f"g.k is Real, cannot be set to {10**400!r}"]


@pytest.mark.parametrize("value", [2**31 - 1, -2**31, 3.0, np.int64(3)])
def test_an_integer_start_value_that_fits_is_set_exactly(fmus, value):
    data = simulate([Component("f", fmus["Faulty"], {"fail_status": value, "fail_at": 1e300})],
                    [], 0.3, 0.1)
    assert len(data) == 4  # accepted and run (fail_status only matters from fail_at on)


# --- a connected input ---------------------------------------------------------------------------

def test_a_start_value_for_a_connected_input_is_refused(fmus):
    comps = [Component("int", fmus["Integrator"], {"u": 3.0}), Component("g", fmus["Gain"])]
    lines = refusal(comps, [Connection("int.x", "g.u"), Connection("g.y", "int.u")])
    assert lines == ["int.u is connected to g.y: its value comes from there and cannot be set"]


def test_a_start_value_for_an_unconnected_input_is_still_set(fmus):
    data = simulate([Component("int", fmus["Integrator"], {"u": 3.0})], [], 0.3, 0.1)
    assert np.allclose(data["int.x"], 3.0 * 0.1 * np.arange(4), rtol=1e-14)  # x_k = k h u


# --- input tables --------------------------------------------------------------------------------

def table_file(tmp_path, text, name="in.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def table_refusal(path):
    with pytest.raises(CoSimulationError) as info:
        InputTable.from_csv(path)
    return str(info.value)


@pytest.mark.parametrize("text", ["", "\n\n", "# only a note\n"])
def test_an_empty_table_says_so(tmp_path, text):
    path = table_file(tmp_path, text)
    assert table_refusal(path) == (f"{path}: empty file (a header line time,instance.variable,... "
                                   f"is needed)")


def test_a_header_without_rows_says_so(tmp_path):
    path = table_file(tmp_path, "time,l.k\n")
    assert table_refusal(path) == f"{path}: no rows"


@pytest.mark.parametrize("cell", ["abc", "1_000", "\u0661", "0x1", "", "1.2.3", "'1'"])
def test_a_text_cell_is_not_a_number(tmp_path, cell):
    path = table_file(tmp_path, f"time,l.k\n0,1\n0.1,{cell}\n")
    assert table_refusal(path) == f"{path}: line 3, column l.k: '{cell}' is not a number"


def test_a_row_of_the_wrong_length_says_so(tmp_path):
    path = table_file(tmp_path, "time,l.k\n0,1\n0.1,2,3\n")
    assert table_refusal(path) == f"{path}: line 3 has 3 fields, the header 2"


def test_a_column_named_twice_says_so(tmp_path):
    path = table_file(tmp_path, "time,l.k,l.k\n0,1,2\n")
    assert table_refusal(path) == f"{path}: column l.k appears more than once"


def test_a_column_without_a_name_says_so(tmp_path):
    path = table_file(tmp_path, "time,,l.k\n0,1,2\n")
    assert table_refusal(path) == f"{path}: column 2 of the header has no name"


def test_a_binary_file_says_so(tmp_path):
    path = tmp_path / "in.csv"
    path.write_bytes(b"\xff\xfe\x00time")
    assert table_refusal(path) == f"{path}: cannot be read as a UTF-8 text file"


def test_a_non_finite_cell_is_still_reported_as_such(tmp_path):
    path = table_file(tmp_path, "time,g.u\n0,1\n0.1,nan\n")
    assert table_refusal(path) == f"{path}: column g.u holds a non-finite value"


def test_notes_and_quoted_names_are_read(tmp_path):
    path = table_file(tmp_path, 'time,"a.m[1,2]"\n0,1\n0.5,2\n# stopped after t = 0.5 s: x\n')
    table = InputTable.from_csv(path)
    assert table.names == ["a.m[1,2]"] and list(table.time) == [0.0, 0.5]


def with_string_input(tmp_path, fmus):
    """Gain.fmu with an extra String input `label` (the binary never sees it:
    the checks refuse before loading)."""
    with zipfile.ZipFile(fmus["Gain"]) as z:
        entries = {name: z.read(name) for name in z.namelist()}
    md = entries["modelDescription.xml"].decode()
    md = md.replace("</ModelVariables>", '<ScalarVariable name="label" valueReference="0" '
                    'causality="input" variability="discrete"><String start="" />'
                    '</ScalarVariable></ModelVariables>')
    entries["modelDescription.xml"] = md.encode()
    path = tmp_path / "Labelled.fmu"
    with zipfile.ZipFile(path, "w") as z:
        for name, data in entries.items():
            z.writestr(name, data)
    return path


def test_a_string_column_is_not_supported(tmp_path, fmus):
    table = InputTable.from_csv(table_file(tmp_path, "time,g.label\n0,1\n"))
    lines = refusal([Component("g", with_string_input(tmp_path, fmus))], inputs=table)
    assert lines == [f"{table.source}: column g.label: String inputs are not supported "
                     f"(only Real, Integer and Boolean)"]


def test_a_parameter_column_is_not_an_input(tmp_path, fmus):
    table = InputTable.from_csv(table_file(tmp_path, "time,g.k\n0,1\n"))
    lines = refusal([Component("g", fmus["Gain"])], inputs=table)
    assert lines == [f"{table.source}: column g.k: g.k is a parameter, not an input"]


@pytest.mark.parametrize("column,cell,need", [("l.k", "4294967297", RANGE), ("l.k", "2.5", RANGE),
                                              ("l.k", "1e300", RANGE), ("l.flag", "2", "0 or 1"),
                                              ("l.flag", "0.5", "0 or 1")])
def test_an_integer_or_boolean_cell_that_does_not_fit_is_refused(tmp_path, fmus, column, cell,
                                                                 need):
    table = InputTable.from_csv(table_file(tmp_path, f"time,{column}\n0,1\n0.2,{cell}\n"))
    lines = refusal([Component("l", fmus["Logic"])], inputs=table)
    kind = "Integer" if column == "l.k" else "Boolean"
    assert lines == [f"{table.source}: column {column}: data row 2 holds {float(cell)!r}, but "
                     f"{column} is {kind} (it must be {need})"]


def test_integer_and_boolean_cells_that_fit_drive_the_inputs(tmp_path, fmus):
    table = InputTable.from_csv(table_file(tmp_path, "time,l.k,l.flag\n0,2147483647,1\n"
                                                     "0.15,-2147483648,0\n"))
    data = simulate([Component("l", fmus["Logic"])], [], 0.3, 0.1, inputs=table)
    assert list(data["l.k"]) == [2**31 - 1, 2**31 - 1, -2**31, -2**31]  # exact, held
    assert list(data["l.negated"]) == [0.0, 0.0, 1.0, 1.0]
