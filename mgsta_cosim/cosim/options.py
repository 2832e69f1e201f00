"""The engine's defaults and choices a command line offers, light to
import (no fmpy, no NumPy): `MAX_UNPACKED_SIZE`, `ALGORITHM_NAMES`."""
from __future__ import annotations

__all__ = ["MAX_UNPACKED_SIZE", "ALGORITHM_NAMES"]

MAX_UNPACKED_SIZE = 2 * 1024**3
"""Default limit (bytes) on the declared uncompressed size of an archive
(FMU or SSP) the master unpacks."""
ALGORITHM_NAMES = ("gauss-seidel", "jacobi")
"""The names of the master algorithms (the keys of algorithms.ALGORITHMS)."""
