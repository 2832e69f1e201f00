"""The campaign's progress bar: runs done, failures, ETA (tqdm, on a
terminal only, as the other commands)."""
from __future__ import annotations

import sys

from tqdm import tqdm

__all__ = ["progress_bar"]


def progress_bar(total: int):
    """A tqdm bar of `total` runs on stderr if it is a terminal (nothing in
    logs/CI). Returns (update, close): update(done, failed, total) moves it
    to `done` runs with `failed` failures shown; close() ends it."""
    bar = tqdm(total=total, unit="run", disable=not sys.stderr.isatty(), leave=False)

    def update(done: int, failed: int, total: int) -> None:
        bar.total = total
        bar.set_postfix(failed=failed, refresh=False)
        bar.update(done - bar.n)

    return update, bar.close
