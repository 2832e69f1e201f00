"""The commands' progress on the terminal, all on stderr (stdout stays the
command's table or JSON): the step bar of `run` and `simulate`, the
campaign's bar and the design's stages. The library reports to callbacks
and prints nothing; these are the callbacks that draw. tqdm is imported at
the first report only (it costs tens of ms at the start)."""
from __future__ import annotations

import sys

__all__ = ["step_progress", "progress_bar", "StageProgress"]


def step_progress():
    """A progress callback update(k, n) for step k of a run's n steps: a
    tqdm bar of n steps (made at the first call) on a terminal, nothing in
    logs/CI."""
    bar = None

    def update(k: int, n: int):
        """Move the bar to step k (made at the first call), closed at k >= n.

        Parameters
        ----------
        k : the step done
        n : the run's steps
        """
        nonlocal bar
        if bar is None:
            from tqdm import tqdm
            bar = tqdm(total=n, unit="step", disable=not sys.stderr.isatty(), leave=False)
        bar.update(k - bar.n)
        if k >= n:
            bar.close()
    return update


def progress_bar(total: int, unit: str = "run"):
    """The campaign's bar of `total` runs (or a tune's candidates, `unit`):
    done, failures, ETA, on stderr if it is a terminal (nothing in logs/CI).

    Parameters
    ----------
    total : the runs in all
    unit : what is counted, default "run"

    Returns
    -------
    (update, close): update(done, failed, total) moves it to `done` runs with
    `failed` failures shown; close() ends it
    """
    from tqdm import tqdm
    bar = tqdm(total=total, unit=unit, disable=not sys.stderr.isatty(), leave=False)

    def update(done: int, failed: int, total: int) -> None:
        """Move the bar to `done` runs with `failed` failures shown.

        Parameters
        ----------
        done : runs done
        failed : failures among them
        total : runs in all
        """
        bar.total = total
        bar.set_postfix(failed=failed, refresh=False)
        bar.update(done - bar.n)

    return update, bar.close


class StageProgress:
    """The design's bounds.Progress callback `progress(stage, done, total)`:
    each stage on sys.stderr as it is when called, a tqdm bar of the
    stage's pairs if it is a terminal, else one line as the stage starts,
    `design: estimating constants (N pairs)...`. Use it as a context
    manager: leaving closes the last bar."""

    def __init__(self):
        """No parameters: the stream is sys.stderr at each call."""
        self.stage = None
        self.bar = None

    def __call__(self, stage: str, done: int, total: int) -> None:
        """Report `done` of `total` pairs of the stage named `stage`; a new
        stage closes the bar of the previous one."""
        if stage != self.stage:
            self.close()
            self.stage = stage
            if sys.stderr.isatty():
                from tqdm import tqdm
                self.bar = tqdm(total=total, desc=f"design: {stage}", unit="pair",
                                unit_scale=True, leave=False, file=sys.stderr)
            else:
                print(f"design: {stage} ({total:,} pairs)...", file=sys.stderr, flush=True)
        if self.bar is not None:
            self.bar.update(done - self.bar.n)

    def close(self) -> None:
        """Close the bar of the current stage, if any."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self) -> "StageProgress":
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False
