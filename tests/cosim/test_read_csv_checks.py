"""read_csv refuses what it would misread (issue 18 J): rows of another
width than the header (they were re-cut to the header's width) and a
header the csv module refuses, each in one line."""
import pytest

from mgsta_cosim.cosim import CoSimulationError, read_csv


def test_rows_of_another_width_are_refused(tmp_path):
    path = tmp_path / "wide.csv"
    path.write_text("time,x\n0,1,2,3\n1,2,3,4\n")
    with pytest.raises(CoSimulationError, match=r"^.*wide\.csv: 4 fields a row, the header has 2$"):
        read_csv(path)


def test_an_unterminated_quote_in_the_header_is_refused(tmp_path):
    path = tmp_path / "quote.csv"
    path.write_text('time,"x\n0,1\n')
    with pytest.raises(CoSimulationError, match="not a CSV header of column names"):
        read_csv(path)


def test_rows_of_the_header_width_are_read(tmp_path):
    path = tmp_path / "ok.csv"
    path.write_text("time,x\n0,1\n1,2\n# stopped\n")
    assert read_csv(path)["x"].tolist() == [1.0, 2.0]
