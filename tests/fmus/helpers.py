"""Small helpers for driving one FMU directly through fmpy in tests."""
from __future__ import annotations

import shutil
from contextlib import contextmanager

import numpy as np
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


def hand_written_law(q, dq, qd, dqd, v, structure=1):
    """The controller at its default parameters written out by hand for
    diagonal Theta, independent of mgsta: s, u, nu = E^+ u (least squares)
    and v' = -k2 phi2(s); u = -k1 phi1(s) + b G0^-1 v (eq:GSTA, structure
    1) or u = G0^-1 (-k1 phi1(s) + b v) (structure 2), G0^-1 by a solve."""
    s = 2.0 * (q - qd) + (dq - dqd)
    ns = np.linalg.norm(s)
    r = ns ** -0.4 if ns > 0 else 0.0
    th = q[2]
    R = np.array([[np.cos(th), np.sin(th), 0], [-np.sin(th), np.cos(th), 0], [0, 0, 1]])
    G0 = (0.0130 * 57 / 1.9) * np.linalg.inv(7.7341 * np.eye(3)) @ R.T
    if structure == 1:
        u = -42.0 * (r + 1.0) * s + 3.0 * np.linalg.solve(G0, v)
    else:
        u = np.linalg.solve(G0, -42.0 * (r + 1.0) * s + 3.0 * v)
    E = np.array([[1, 1, 1, 1], [1, -1, 1, -1], [0.11, -0.11, -0.11, 0.11]]) / 0.042
    nu = np.linalg.lstsq(E, u, rcond=None)[0]  # minimum-norm solution = E^+ u
    vdot = -13.0 * (0.6 * r + 1.0) * (r + 1.0) * s
    return s, u, nu, vdot
