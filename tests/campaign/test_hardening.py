"""Campaign hardening (issue 18): resume trusts a run only when all its
records are on the disk, and reads back only what a campaign writes."""
import pytest

from mgsta_cosim.campaign import campaign, parse_spec
from mgsta_cosim.cosim import CoSimulationError

SPEC = {"stop_time": 0.2, "step": 1e-3, "fmus": "native", "runs": 3, "method": "random",
        "seed": 4, "parameters": {"controller.k2": {"uniform": [8.0, 12.0]}}}


@pytest.fixture(scope="module")
def done(models, tmp_path_factory):
    """A finished 3-run campaign: (its folder, runs.csv text, envelope.csv text)."""
    out = tmp_path_factory.mktemp("done") / "c"
    campaign(parse_spec(SPEC), workers=1, out=out, models=models)
    return out, (out / "runs.csv").read_text(), (out / "envelope.csv").read_text()


def bad_cell(line, index, text):
    """`line` of runs.csv with cell `index` replaced by `text`."""
    cells = line.split(",")
    return ",".join([*cells[:index], text, *cells[index + 1:]])


def ids(text):
    return sorted(int(line.split(",")[0]) for line in text.splitlines())


@pytest.mark.slow
def test_resume_redoes_a_run_whose_envelope_sample_was_lost(done, models, tmp_path):
    _, runs, envelope = done
    out = tmp_path / "c"
    out.mkdir()
    (out / "runs.csv").write_text(runs)  # every row, as after a kill
    lines = envelope.splitlines(keepends=True)
    (out / "envelope.csv").write_text("".join(lines[:-1]) + lines[-1][:30])  # the last one torn
    campaign(parse_spec(SPEC), workers=1, out=out, resume=True, models=models)
    assert (out / "envelope.csv").read_text() == envelope
    assert (out / "runs.csv").read_text() == runs


@pytest.mark.slow
def test_resume_drops_an_envelope_sample_without_its_row(done, models, tmp_path):
    _, runs, envelope = done
    out = tmp_path / "c"
    out.mkdir()
    (out / "runs.csv").write_text("".join(runs.splitlines(keepends=True)[:2]))  # run 0 only
    (out / "envelope.csv").write_text(envelope)  # every sample: the others lost their row
    campaign(parse_spec(SPEC), workers=1, out=out, resume=True, models=models)
    assert ids((out / "envelope.csv").read_text()) == [-1, 0, 1, 2]
    assert (out / "runs.csv").read_text() == runs


@pytest.mark.slow
def test_the_envelope_sample_is_written_before_the_row(models, tmp_path, monkeypatch):
    """When a run's envelope sample is written its row is not yet in
    runs.csv: a campaign stopped between the two has the sample alone
    (dropped on resume), never the row alone."""
    from mgsta_cosim.campaign import results

    real = results.Table.append_envelope
    seen = []

    def envelope_then_check(self, run_id, s_norm):
        real(self, run_id, s_norm)
        if run_id >= 0:
            seen.append(self.runs.is_file() and f"\n{run_id}," in self.runs.read_text())

    monkeypatch.setattr(results.Table, "append_envelope", envelope_then_check)
    campaign(parse_spec(SPEC), workers=1, out=tmp_path / "c", models=models)
    assert seen == [False, False, False]


@pytest.mark.parametrize("edit, problem", [
    (lambda lines: lines + ["-1" + lines[1][1:]], "line 5: run id -1 is not one of this campaign's 0..2"),
    (lambda lines: lines + ["7" + lines[1][1:]], "line 5: run id 7 is not one of"),
    (lambda lines: lines + [lines[2]], "line 5: run 1 is there twice"),
    (lambda lines: lines[:2] + ["x" + lines[2][1:]], "line 3: 'x' is not a whole number"),
    (lambda lines: lines[:2] + [lines[2].replace(",not converged,", ",fine,")], "line 3: status 'fine'"),
    (lambda lines: lines[:2] + [lines[2].rstrip("\n") + ",extra\n"], "line 3: 13 fields, the header has 12"),
    (lambda lines: lines[:2] + [bad_cell(lines[2], 2, "1_0")], "line 3: '1_0' is not a number"),
    (lambda lines: lines[:2] + [bad_cell(lines[2], 1, "9" * 5000)], "line 3: '99999"),
])
def test_resume_refuses_a_runs_csv_the_campaign_did_not_write(done, models, tmp_path, edit, problem):
    _, runs, envelope = done
    out = tmp_path / "c"
    out.mkdir()
    text = "".join(edit(runs.splitlines(keepends=True)))
    (out / "runs.csv").write_text(text)
    (out / "envelope.csv").write_text(envelope)
    with pytest.raises(CoSimulationError) as info:
        campaign(parse_spec(SPEC), workers=1, out=out, resume=True, models=models)
    assert str(info.value).startswith(f"{out / 'runs.csv'}, ") and problem in str(info.value)
    assert len(str(info.value).splitlines()) == 1
    assert (out / "runs.csv").read_text() == text


@pytest.mark.parametrize("data, problem", [
    (b"\xff\xfe\x00\x01binary\n", "line 1: not UTF-8 text"),
    ("id,seed,caf\xe9\n".encode("latin-1"), "line 1: not UTF-8 text"),
    (b"id,seed\n\x00\x00\n", "line 2: a NUL byte"),
])
def test_resume_refuses_a_binary_or_latin_1_runs_csv(models, tmp_path, data, problem):
    out = tmp_path / "c"
    out.mkdir()
    (out / "runs.csv").write_bytes(data)
    with pytest.raises(CoSimulationError) as info:
        campaign(parse_spec(SPEC), workers=1, out=out, resume=True, models=models)
    assert str(info.value) == f"{out / 'runs.csv'}, {problem} (not written by a campaign); use another --out"
    assert (out / "runs.csv").read_bytes() == data


@pytest.mark.slow
def test_a_dask_campaign_stopped_mid_scatter_logs_no_traceback(models, monkeypatch, capfd):
    """Ctrl-C while the SSP is scattered: closing the client mid-operation
    makes the in-process scheduler log a traceback (seen under load); the
    campaign silences distributed's loggers before it closes them."""
    import logging

    import distributed

    from mgsta_cosim.campaign import runner

    for name in ("distributed", "tornado"):   # restored after the test
        monkeypatch.setattr(logging.getLogger(name), "level", logging.getLogger(name).level)
    real_close = distributed.Client.close

    def scatter(self, *args, **kwargs):
        raise KeyboardInterrupt

    def close(self, *args, **kwargs):
        try:
            raise OSError("stream closed")
        except OSError:
            logging.getLogger("distributed.core").exception("Exception while handling op scatter")
        return real_close(self, *args, **kwargs)

    monkeypatch.setattr(distributed.Client, "scatter", scatter)
    monkeypatch.setattr(distributed.Client, "close", close)
    logged = []
    handler = logging.Handler()
    handler.emit = logged.append
    logging.getLogger("distributed.core").addHandler(handler)
    try:
        closed = runner.Closed(b"not an ssp", "0" * 64)
        with pytest.raises(KeyboardInterrupt):
            list(runner.dask_runs(closed, [], "local-dask", 1))
    finally:
        logging.getLogger("distributed.core").removeHandler(handler)
    assert [r.getMessage() for r in logged if r.exc_info] == []
    assert "Traceback" not in capfd.readouterr().err
