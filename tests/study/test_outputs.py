"""`mgsta_cosim.study.outputs` on its own: the lock is exclusive and only ever
removed by its holder, a stale one is taken over once, and `commit` moves a
run's files in together and leaves none of an older run beside them."""
import subprocess

import pytest

from mgsta_cosim.study.outputs import OutputError, OutputFiles, lock_path, staging_folder


def dead_pid():
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


def test_a_second_holder_in_the_same_process_is_refused(tmp_path):
    csv = tmp_path / "r.csv"
    with OutputFiles(csv):
        with pytest.raises(OutputError, match="is writing this output: .*r.csv.lock exists"):
            with OutputFiles(csv):
                pass
        assert staging_folder(csv).is_dir()      # the refused one touched nothing of ours
    assert not lock_path(csv).exists() and not staging_folder(csv).exists()


def test_a_lock_replaced_under_the_holder_is_not_removed(tmp_path):
    csv = tmp_path / "r.csv"
    with OutputFiles(csv):
        lock_path(csv).write_text("1\n")          # someone else's now
    assert lock_path(csv).read_text() == "1\n"


def test_stale_lock_taken_over_once(tmp_path):
    csv = tmp_path / "r.csv"
    lock_path(csv).write_text(f"{dead_pid()}\n")
    with pytest.warns(UserWarning, match="which no longer runs"):
        with OutputFiles(csv) as files:
            assert lock_path(csv).read_text() == files.token
            with pytest.raises(OutputError, match="is writing this output"):
                with OutputFiles(csv):            # the lock is live again: no second takeover
                    pass


def test_a_takeover_under_way_is_respected(tmp_path):
    csv = tmp_path / "r.csv"
    lock_path(csv).write_text(f"{dead_pid()}\n")
    guard = tmp_path / "r.csv.lock.takeover"
    guard.write_text("")
    with pytest.raises(OutputError, match=f"being taken over by another run .*remove {guard}"):
        with OutputFiles(csv):
            pass
    assert guard.exists() and lock_path(csv).exists() and not staging_folder(csv).exists()


def test_commit_moves_what_is_complete_and_removes_the_rest_of_the_set(tmp_path):
    csv = tmp_path / "r.csv"
    for name, text in (("r.csv", "old"), ("r_a.png", "old a"), ("r_b.txt", "old b"),
                       ("other.txt", "not of the set")):
        (tmp_path / name).write_text(text)
    with OutputFiles(csv, ["r_a.png", "r_b.txt"]) as files:
        files.staged_csv.write_text("new")
        files.staged("r_a.png").write_text("half written")
        assert (tmp_path / "r.csv").read_text() == "old"   # nothing moves before commit
        assert files.final(files.staged("r_a.png")) == tmp_path / "r_a.png"
        assert files.commit(["r.csv"]) == [csv]
    assert {p.name: p.read_text() for p in tmp_path.iterdir()} == {"r.csv": "new",
                                                                  "other.txt": "not of the set"}


def test_without_commit_the_folder_is_as_it_was(tmp_path):
    csv = tmp_path / "new" / "deeper" / "r.csv"
    with OutputFiles(csv) as files:
        files.staged_csv.write_text("time\n")
    assert list(tmp_path.iterdir()) == []


def test_results_that_cannot_be_moved_in_are_kept(tmp_path):
    """The CSV's place became a folder during the run: the rows stay in the
    staging folder, and the message says where."""
    csv = tmp_path / "r.csv"
    with pytest.raises(OutputError, match=f"Is a directory; they are kept in {staging_folder(csv)}"):
        with OutputFiles(csv) as files:
            files.staged_csv.write_text("time\n0.0\n")
            csv.mkdir()
            files.commit()
    assert (staging_folder(csv) / "r.csv").read_text() == "time\n0.0\n"
    assert not lock_path(csv).exists()


def test_a_csv_not_kept_is_staged_only_and_an_old_one_stays(tmp_path):
    """csv_kept=False (--results without csv): the staged CSV is never moved
    in, a CSV in place is left as it is, the companions are committed."""
    csv = tmp_path / "r.csv"
    csv.write_text("old\n")
    (tmp_path / "r.mat").write_text("old mat\n")
    with OutputFiles(csv, ["r.mat"], csv_kept=False) as files:
        files.staged_csv.write_text("new\n")
        files.staged("r.mat").write_text("new mat\n")
        assert files.commit() == [tmp_path / "r.mat"]
        assert files.commit([csv.name]) == []
        assert files.public(f"cannot write {files.staged_csv}") == f"cannot write {csv}"
    assert csv.read_text() == "old\n" and (tmp_path / "r.mat").read_text() == "new mat\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.csv", "r.mat"]
