"""The SSP systems of the system-campaign tests, made of the engine tests'
own C FMUs (c_fmus), with closed forms:

- a ramp: `drive` (Gain, y = k u, u set by the spec) into `ramp`
  (Integrator): ramp.x(t) = x0 + k u t, exactly at every step (explicit
  Euler on a constant input);
- a decay: `decay` (Integrator) fed back through `fb` (Gain, k < 0):
  decay.x_n = x0 (1 + k h)^n;
- Faulty beside the ramp (its `fail_at` sampled): a run fails from there;
- Stopper beside the ramp (y = t): the run ends at its `end_at`.
"""
from __future__ import annotations

from pathlib import Path

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, System, write_ssp


def plant_ssp(folder: Path, faulty: bool = False, stopper: bool = False) -> Path:
    """Write Plant.ssp (the ramp and the decay; with `faulty`, Faulty too;
    with `stopper`, Stopper) into `folder`, with the variants "base"
    (drive.u = 1) and "fast" (drive.u = 2); returns its path."""
    fmus = built_fmus()
    comps = [Component("drive", fmus["Gain"]), Component("ramp", fmus["Integrator"]),
             Component("decay", fmus["Integrator"]), Component("fb", fmus["Gain"])]
    links = [Connection("drive.y", "ramp.u"), Connection("decay.x", "fb.u"),
             Connection("fb.y", "decay.u")]
    if faulty:
        comps.append(Component("faulty", fmus["Faulty"]))
    if stopper:
        comps.append(Component("stopper", fmus["Stopper"]))
    base = {"drive.u": 1.0, "drive.k": 1.0, "decay.x0": 1.0, "fb.k": -1.0}
    sets = {"base": base, "fast": {**base, "drive.u": 2.0}}
    return write_ssp(System("Plant", comps, links, sets), Path(folder) / "Plant.ssp")
