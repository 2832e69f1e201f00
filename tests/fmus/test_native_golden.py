"""The native controller FMU gives, bit for bit, the outputs the native FMU
built before the generic C core gave (tests/fmus/data/README.md): driven with the
same inputs, step sizes and parameters, every output equals its recorded
value exactly."""
import csv
from pathlib import Path

import numpy as np
import pytest

from hosts.fmu_driver import INPUTS, OUTPUTS, drive

GOLDEN = Path(__file__).parent / "data" / "native_controller_golden.csv"
CASES = {
    1: (1e-2, {}),
    2: (1e-3, {"k1": 30.0, "k2": 7.5, "p": 0.5, "alpha": 1.3, "beta": 0.7, "b": 2.0,
               "Theta[1]": 1.5, "Theta[2]": 2.5, "Theta[3]": 3.0,
               "Mn[1]": 9.4, "Mn[2]": 9.4, "Mn[3]": 0.19,
               "v0[1]": 0.1, "v0[2]": -0.2, "v0[3]": 0.3}),
}


def golden(case: int) -> tuple[np.ndarray, np.ndarray]:
    """Inputs (INPUTS order) and outputs (OUTPUTS order) of `case`."""
    with open(GOLDEN, newline="") as f:
        rows = csv.reader(line for line in f if not line.startswith("#"))
        header = next(rows)
        assert header == ["case", *INPUTS, *OUTPUTS]
        data = np.array([[float(x) for x in row[1:]] for row in rows if int(row[0]) == case])
    return data[:, :len(INPUTS)], data[:, len(INPUTS):]


@pytest.mark.parametrize("case", sorted(CASES))
def test_outputs_equal_the_pre_core_build_bit_for_bit(models, case):
    h, parameters = CASES[case]
    inputs, expected = golden(case)
    assert len(inputs) > 100
    outputs = drive(models / "MGSTAControllerNative.fmu", inputs, h, parameters)
    assert np.array_equal(outputs, expected)
