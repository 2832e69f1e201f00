"""Small helpers for driving one FMU directly through fmpy in tests."""
from __future__ import annotations

import shutil
from contextlib import contextmanager

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


@contextmanager
def open_fmu(path, name="instance", parameters=None, initialize=True):
    """Instantiate an FMU (optionally set parameters and initialize); yields
    (fmu, {variable name: value reference}); frees everything on exit."""
    md = read_model_description(str(path))
    unzipdir = extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.instantiate()
    try:
        if initialize:
            fmu.setupExperiment(startTime=0.0)
            for key, value in (parameters or {}).items():
                fmu.setReal([vr[key]], [value])
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
        yield fmu, vr
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)


def get(fmu, vr, name, size):
    """Read name[1..size] as a list."""
    return fmu.getReal([vr[f"{name}[{i}]"] for i in range(1, size + 1)])


def put(fmu, vr, name, values):
    """Write name[1..len(values)]."""
    fmu.setReal([vr[f"{name}[{i}]"] for i in range(1, len(values) + 1)], list(values))
