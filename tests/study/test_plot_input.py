"""Reading a run CSV for the figures (issue 18 N): a long run is decimated
to the rows of each bucket's extremes, every drawn line keeping the
minimum and maximum of each bucket; a short one is read whole."""
import numpy as np
import pytest

from mgsta_cosim.study.plot_input import BUCKETS, FULL, NEEDED, read_for_plot


def write(path, rows):
    """`rows` (2-D, the NEEDED columns) as a run CSV at `path`."""
    with open(path, "w") as file:
        file.write(",".join(NEEDED) + "\n")
        file.writelines(",".join(map(repr, row)) + "\n" for row in rows.tolist())


def drawn_lines(rows):
    """Every line the figures draw, computed here from the full table:
    each column but time, ||s||, |q_i - q_d,i|."""
    col = {name: rows[:, j] for j, name in enumerate(NEEDED)}
    s = np.stack([col[f"controller.s[{i}]"] for i in (1, 2, 3)], axis=1)
    lines = [rows[:, j] for j in range(1, len(NEEDED))]
    lines.append(np.sqrt((s * s).sum(axis=1)))
    lines += [abs(col[f"robot.q[{i}]"] - col[f"reference.qd[{i}]"]) for i in (1, 2, 3)]
    return lines


@pytest.fixture
def long_run(tmp_path):
    """A run of 3 * FULL + 17 rows: chattering noise on slow sines."""
    n = 3 * FULL + 17
    rng = np.random.default_rng(7)
    t = np.arange(n) * 1e-3
    rows = np.sin(t[:, None] * np.arange(1, len(NEEDED) + 1)) + rng.normal(0, 0.1, (n, len(NEEDED)))
    rows[:, 0] = t
    write(tmp_path / "long.csv", rows)
    return tmp_path / "long.csv", rows


def test_each_line_keeps_every_buckets_minimum_and_maximum(long_run):
    path, rows = long_run
    got = read_for_plot(path)
    assert got.rows == got.total == len(rows)
    buckets = -(-len(rows) // got.size)
    assert BUCKETS <= buckets <= 2 * BUCKETS
    assert len(got.data) <= 2 * len(drawn_lines(rows[:1])) * buckets
    kept = rows[got.index]
    assert np.array_equal(np.column_stack([got.data[c] for c in NEEDED]), kept)
    for full, decimated in zip(drawn_lines(rows), drawn_lines(kept)):
        for k in range(buckets):
            inside = (got.index >= k * got.size) & (got.index < (k + 1) * got.size)
            bucket = full[k * got.size:(k + 1) * got.size]
            assert decimated[inside].min() == bucket.min()
            assert decimated[inside].max() == bucket.max()


def test_a_window_is_decimated_on_its_own_rows(long_run):
    path, rows = long_run
    got = read_for_plot(path, window=(10.0, 12.0))
    inside = rows[(rows[:, 0] >= 10.0) & (rows[:, 0] <= 12.0)]
    assert got.rows == len(inside) and got.size == 1
    assert np.array_equal(got.data["time"], inside[:, 0])


def test_a_short_run_is_read_whole(tmp_path):
    rows = np.random.default_rng(3).random((FULL, len(NEEDED)))
    rows[:, 0] = np.arange(FULL)
    write(tmp_path / "short.csv", rows)
    got = read_for_plot(tmp_path / "short.csv")
    assert got.size == 1
    assert np.array_equal(np.column_stack([got.data[c] for c in NEEDED]), rows)
