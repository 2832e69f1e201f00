"""Value exchange between the master's row of values and the FMUs.

The row (one float64 per variable the master handles) is laid out so that
every batch owns a contiguous slice: a Real get writes straight into the
row and a Real set reads straight from it (ctypes arrays alias the NumPy
memory, nothing is allocated per step). Integer and Boolean values go
through a small buffer of their own C type.
"""
from __future__ import annotations

import ctypes

import numpy as np
from fmpy.fmi2 import fmi2ValueReference

from .instance import CTYPES, FmuFailure
from .status import failed

__all__ = ["Transfer", "Get", "Set", "NonFiniteValue"]


class NonFiniteValue(Exception):
    """A connection carries NaN or infinity.

    Parameters
    ----------
    source : the output, instance.variable
    target : the input, instance.variable
    value : the value carried
    """

    def __init__(self, source: str, target: str, value: float):
        super().__init__(f"non-finite value {value!r} on connection {source} -> {target}")


class Transfer:
    """One batched fmi2Get<Type> or fmi2Set<Type> on the row slice [start, start + n).

    Parameters
    ----------
    inst : the FmuInstance
    kind : "get" or "set"
    type_ : "Real", "Integer" or "Boolean"
    vrs : the n value references
    row : the master's row of values
    start : the slice's first slot
    """

    def __init__(self, inst, kind: str, type_: str, vrs, row: np.ndarray, start: int):
        n = len(vrs)
        self.inst, self.n, self.row = inst, n, row
        self.function = f"fmi2{kind.capitalize()}{type_}"
        self.func = inst.raw(self.function)
        self.component = inst.fmu.component
        self.vr = (fmi2ValueReference * n)(*vrs)
        self.region = row[start:start + n]
        if type_ == "Real":
            self.buffer = (ctypes.c_double * n).from_address(self.region.ctypes.data)
            self.typed = None
        else:
            self.buffer = (CTYPES[type_] * n)()
            self.typed = np.ctypeslib.as_array(self.buffer)

    def _call(self):
        status = self.func(self.component, self.vr, self.n, self.buffer)
        if failed(status):
            raise FmuFailure(self.inst, self.function, status)


class Get(Transfer):
    def __call__(self):
        self._call()
        if self.typed is not None:
            self.region[:] = self.typed


class Set(Transfer):
    """A set; with `sources` it first copies the connected values into its slice.

    Parameters
    ----------
    args : Transfer's
    sources : row slots of the connected outputs, or None
    labels : the (source, target) names, for reports
    check : check the copied values (Reals) for NaN or infinity
    """

    def __init__(self, *args, sources=None, labels=(), check=True):
        super().__init__(*args)
        self.sources = None if sources is None else np.asarray(sources, dtype=np.intp)
        self.labels = list(labels)  # (source, target) names, for reports
        self.check = check and self.typed is None and self.sources is not None

    def transfer(self):
        """Copy the connected outputs' values into this set's slice."""
        np.take(self.row, self.sources, out=self.region)
        if self.check:
            total = self.region.sum()
            if total - total != 0:  # NaN or infinity (or an overflowing sum)
                bad = np.flatnonzero(~np.isfinite(self.region))
                if bad.size:
                    source, target = self.labels[bad[0]]
                    raise NonFiniteValue(source, target, float(self.region[bad[0]]))

    def __call__(self):
        if self.sources is not None:
            self.transfer()
        self.send()

    def send(self):
        """Call fmi2Set<Type> with the slice's values."""
        if self.typed is not None:
            self.typed[:] = self.region
        self._call()
