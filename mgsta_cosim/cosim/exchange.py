"""Value exchange between the master's row of values and the FMUs.

The row (one float64 per variable the master handles) is laid out so that
every batch owns a contiguous slice: a Real get writes straight into the
row and a Real set reads straight from it (ctypes arrays alias the NumPy
memory, nothing is allocated per step). Integer and Boolean values go
through a small buffer of their own C type.

An FMI 3.0 transfer makes one fmi3Get/Set<Type> call per array variable
(FMI 3 gets and sets whole arrays): a get reads every array it touches into
a buffer of its own and takes the elements; a set writes its elements into
the instance's held values (instance3.Held) and sets each whole array from
there, the other elements as held.
"""
from __future__ import annotations

import ctypes

import numpy as np
from fmpy.fmi2 import fmi2ValueReference
from fmpy.fmi3 import fmi3ValueReference

from .instance import CTYPES, FmuFailure
from .instance3 import C_TYPES, FMI3_NAMES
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


def _pointer(array, index: int):
    """A ctypes pointer to an element of a ctypes array.

    Parameters
    ----------
    array : the ctypes array (kept alive by the caller)
    index : the element's position
    """
    return ctypes.cast(ctypes.addressof(array) + index * ctypes.sizeof(array._type_),
                       ctypes.POINTER(array._type_))


class Transfer:
    """One batched fmi2Get<Type> or fmi2Set<Type> (FMI 3.0: fmi3Get/Set<Type>
    per array) on the row slice [start, start + n).

    Parameters
    ----------
    inst : the FmuInstance
    kind : "get" or "set"
    type_ : "Real", "Integer" or "Boolean"
    variables : the n variables (FMI 3.0: instance3.Element)
    row : the master's row of values
    start : the slice's first slot
    """

    def __init__(self, inst, kind: str, type_: str, variables, row: np.ndarray, start: int):
        n = len(variables)
        self.inst, self.n, self.row, self.type = inst, n, row, type_
        self.component = inst.fmu.component
        self.region = row[start:start + n]
        self.calls = None
        if inst.prefix == "fmi3":
            self._arrays(kind, type_, variables)
        else:
            self.function = f"fmi2{kind.capitalize()}{type_}"
            self.vr = (fmi2ValueReference * n)(*[v.valueReference for v in variables])
            if type_ == "Real":
                self.buffer = (ctypes.c_double * n).from_address(self.region.ctypes.data)
                self.typed = None
            else:
                self.buffer = (CTYPES[type_] * n)()
                self.typed = np.ctypeslib.as_array(self.buffer)
        self.func = inst.raw(self.function)

    def _arrays(self, kind: str, type_: str, variables) -> None:
        """Lay out an FMI 3.0 transfer: one call per run of the arrays of
        `variables` that lie one after the other in `buffer` (a get: all of
        them; a set: those adjacent among the held values).

        `buffer` holds the arrays' values (a set's: the instance's held values),
        `typed` is it as NumPy, `place` the position of each element in it,
        `vr` the arrays' value references in call order, `count`, `at` and
        `size` each call's number of value references, first position and
        number of values, `calls` the same as ctypes arguments.

        Parameters
        ----------
        kind : "get" or "set"
        type_ : the master's type
        variables : the instance3.Element list
        """
        self.function = f"fmi3{kind.capitalize()}{FMI3_NAMES[type_]}"
        arrays = list(dict.fromkeys(v.valueReference for v in variables))
        sizes = {v.valueReference: v.size for v in variables}
        if kind == "set":
            held = self.inst.held(type_)
            self.buffer, offset = held.buffer, held.offset
        else:
            offset, at = {}, 0
            for vr in arrays:
                offset[vr], at = at, at + sizes[vr]
            self.buffer = (C_TYPES[type_] * at)()
        self.typed = np.ctypeslib.as_array(self.buffer)
        self.place = np.array([offset[v.valueReference] + v.index for v in variables],
                              dtype=np.intp)
        self.vr = (fmi3ValueReference * len(arrays))(*arrays)
        runs = []  # [first array, arrays, first position, values]
        for i, vr in enumerate(arrays):
            if runs and runs[-1][2] + runs[-1][3] == offset[vr]:
                runs[-1][1] += 1
                runs[-1][3] += sizes[vr]
            else:
                runs.append([i, 1, offset[vr], sizes[vr]])
        self.count, self.at, self.size = (np.array([r[j] for r in runs], dtype=np.uintp)
                                          for j in (1, 2, 3))
        self.calls = [(_pointer(self.vr, first), count, _pointer(self.buffer, at), size)
                      for first, count, at, size in runs]

    def _call(self):
        if self.calls is None:
            status = self.func(self.component, self.vr, self.n, self.buffer)
            if failed(status):
                raise FmuFailure(self.inst, self.function, status)
            return
        for vr, count, values, size in self.calls:
            status = self.func(self.component, vr, count, values, size)
            if failed(status):
                raise FmuFailure(self.inst, self.function, status)


class Get(Transfer):
    def __call__(self):
        self._call()
        if self.calls is not None:
            self.region[:] = self.typed[self.place]
        elif self.typed is not None:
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
        self.check = check and self.type == "Real" and self.sources is not None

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
        """Call fmi2Set<Type> with the slice's values (FMI 3.0: into the held
        values, then fmi3Set<Type> of each whole array)."""
        if self.calls is not None:
            self.typed[self.place] = self.region
        elif self.typed is not None:
            self.typed[:] = self.region
        self._call()
