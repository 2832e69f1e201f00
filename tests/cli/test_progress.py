"""The design's progress display, cli.progress.StageProgress: a bar per
stage on a terminal and one line per stage elsewhere, on stderr only."""
import io
import sys

from mgsta_cosim.cli.progress import StageProgress


def test_stage_lines_on_a_stderr_that_is_no_terminal(capsys):
    with StageProgress() as progress:
        progress("estimating constants", 0, 1234567)
        progress("estimating constants", 1000, 1234567)
        progress("Q check", 0, 10)
        progress("Q check", 10, 10)
    assert capsys.readouterr() == ("", "design: estimating constants (1,234,567 pairs)...\n"
                                       "design: Q check (10 pairs)...\n")


class FakeTerminal(io.StringIO):
    def isatty(self):
        return True


def test_a_bar_on_a_terminal(monkeypatch, capsys):
    terminal = FakeTerminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    with StageProgress() as progress:
        progress("estimating constants", 0, 100)
        assert progress.bar is not None and progress.bar.total == 100
        progress("estimating constants", 40, 100)
        assert progress.bar.n == 40
        progress("Q check", 0, 50)
        assert progress.bar.total == 50 and progress.bar.desc == "design: Q check"
    assert progress.bar is None
    text = terminal.getvalue()
    assert "design: estimating constants:   0%" in text and "design: Q check:   0%" in text
    assert "pairs)..." not in text   # no stage lines on a terminal
    assert capsys.readouterr().out == ""
