"""How a campaign's rows reach the disk (fsync at most once a SYNC_PERIOD
per file, all of them at the end) and how Dask runs are chunked."""
import csv
import os

import numpy as np
import pytest

from mgsta_cosim.campaign import results, runner
from mgsta_cosim.campaign.results import Table
from mgsta_cosim.campaign.spec import METRICS


def row(run_id: int) -> dict:
    """A runs.csv row of run `run_id` (no sampled parameters)."""
    return {"id": run_id, "seed": 100 + run_id, **{m: 0.5 * run_id for m in METRICS},
            "pass": True, "status": "converged", "message": ""}


@pytest.fixture
def fsyncs(monkeypatch):
    """The paths (of the campaign's files) os.fsync is called on, in order."""
    seen = []
    real = os.fsync

    def counting(fd):
        seen.append(os.path.basename(os.readlink(f"/proc/self/fd/{fd}")))
        return real(fd)

    monkeypatch.setattr(os, "fsync", counting)
    return seen


@pytest.mark.parametrize("period, during", [
    (1e9, ["envelope.csv", "runs.csv"]),  # only the first row's files before sync
    (0.0, ["envelope.csv", "runs.csv"] * 5),  # every row's
])
def test_rows_are_written_at_once_and_synced_within_the_period(tmp_path, monkeypatch, fsyncs,
                                                               period, during):
    monkeypatch.setattr(results, "SYNC_PERIOD", period)
    table = Table(tmp_path, [])
    samples = {i: np.linspace(0.0, 1.0 + i, 7) for i in range(5)}
    for i in range(5):
        table.append(row(i), samples[i])
        # written out at once: another reader sees the row and its sample
        with open(tmp_path / "runs.csv", newline="") as f:
            assert [int(r["id"]) for r in csv.DictReader(f)] == list(range(i + 1))
        assert len((tmp_path / "envelope.csv").read_text().splitlines()) == i + 1
    assert fsyncs == during
    table.sync()
    # what waited is synced at the end, the envelope first; nothing twice
    assert fsyncs == during + (["envelope.csv", "runs.csv"] if period > 1 else [])
    table.sync()
    assert len(fsyncs) == len(during) + (2 if period > 1 else 0)
    rows, envelope = table.rows(5)
    assert sorted(rows) == list(range(5))
    for i in range(5):
        assert envelope[i].tolist() == samples[i].tolist()


@pytest.mark.parametrize("count, workers", [(0, 2), (1, 2), (7, 2), (100, 2), (1000, 2),
                                            (1000, 7)])
def test_dask_chunks_cover_every_run_once_in_order(count, workers):
    jobs = list(range(count))
    chunks = runner.chunked(jobs, workers)
    assert [j for c in chunks for j in c] == jobs
    assert all(1 <= len(c) <= runner.DASK_CHUNK for c in chunks)
    if count >= 4 * workers:  # enough for every worker to have several
        assert len(chunks) >= 4 * workers
    else:
        assert all(len(c) == 1 for c in chunks)
