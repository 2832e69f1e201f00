"""The recorder's on_complete hook (issue 18 A): called once a complete
run's CSV is closed and before it is read back, which then reads it from
where the hook moved it; never for a run that stopped early."""
import numpy as np

from mgsta_cosim.cosim.recorder import Recorder


def record_three(recorder):
    for k in range(3):
        recorder.record(k, 0.1 * k, np.array([10.0 * k]))


def test_a_complete_run_calls_the_hook_before_reading_back(tmp_path):
    calls = []

    def moved(rows):
        calls.append(rows)
        return (tmp_path / "part.csv").rename(tmp_path / "final.csv")

    recorder = Recorder(3, ["a"], np.array([0]), tmp_path / "part.csv", on_complete=moved)
    record_three(recorder)
    data = recorder.finish(None, 0.0)
    assert calls == [3]
    assert data["a"].tolist() == [0.0, 10.0, 20.0]
    assert not (tmp_path / "part.csv").exists()


def test_a_stopped_run_does_not_call_the_hook(tmp_path):
    calls = []
    recorder = Recorder(5, ["a"], np.array([0]), tmp_path / "part.csv", on_complete=calls.append)
    record_three(recorder)
    assert len(recorder.finish("interrupted", 0.0)) == 3
    assert calls == []
