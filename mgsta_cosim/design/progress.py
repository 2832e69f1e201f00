"""The design command's progress, on stderr only (stdout stays the table or
valid JSON): a tqdm bar per stage on a terminal, else one line per stage,
`design: estimating constants (N pairs)...`. The design functions take it
as their `progress` callback (bounds.Progress) and print nothing themselves."""
from __future__ import annotations

import sys

from tqdm import tqdm

__all__ = ["StageProgress"]


class StageProgress:
    """A bounds.Progress callback `progress(stage, done, total)` that shows
    each stage on sys.stderr as it is when called: a tqdm bar of the
    stage's pairs if it is a terminal, else one line as the stage starts.
    Use it as a context manager: leaving closes the last bar."""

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
