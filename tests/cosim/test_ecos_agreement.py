"""An independent engine agrees: the same SSP files run in ecos (ecospy's
Python API, in this process so that the pythonfmu FMUs have their Python
host) and in our master in Jacobi mode give the same trajectories."""
import numpy as np
import pytest

from c_fmus import built_fmus
from ecos_env import load_ecospy, variant_folder
from mgsta_cosim.cosim import Component, Connection, System, simulate_system, write_ssp

try:
    ecospy = load_ecospy()
except (ImportError, OSError) as exc:  # the engine's binary cannot load here
    pytest.skip(f"the ecos engine cannot load: {exc}", allow_module_level=True)
EcosLib, EcosSimulation = ecospy.EcosLib, ecospy.EcosSimulation

GETTERS = {"Real": "get_real", "Integer": "get_integer", "Boolean": "get_bool"}


def ecos_run(ssp, step, n_steps, names, types=None, parameter_set=None) -> np.ndarray:
    """Every variable in `names` (instance.variable) after ecos's init and
    after each of its steps, as an (n_steps + 1, len(names)) array."""
    EcosLib.set_log_level("warn")
    sim = EcosSimulation(ssp_path=str(ssp), step_size=step)
    try:
        assert sim.init(parameter_set=parameter_set)
        readers = [(getattr(sim, GETTERS[(types or {}).get(n, "Real")]), n.replace(".", "::", 1))
                   for n in names]
        rows = np.empty((n_steps + 1, len(names)))
        rows[0] = [get(i) for get, i in readers]
        for k in range(1, n_steps + 1):
            sim.step()
            rows[k] = [get(i) for get, i in readers]
        sim.terminate()
    finally:
        sim.free()
    return rows


def as_table(data: np.ndarray, names) -> np.ndarray:
    return np.column_stack([data[n] for n in names])


@pytest.mark.parametrize("scenario", ["paper", "disturbed"])
@pytest.mark.slow
def test_closed_loop_agrees_with_ecos(models, scenario, tmp_path):
    """ClosedLoop.ssp's variant of `scenario` (in ecos: as the
    SystemStructure.ssd of an unpacked copy, its set applied by name), 10 s at 1 ms. ecos adds the step up (t += h) where
    the master computes t_k = k h: with ecos's clock the master's Jacobi is
    bit for bit ecos; with its own clock (q_d(t) and sin(t) evaluated at
    times some 1e-14 apart) the trajectories q, dq, s, v stay within 1e-9,
    and every other variable within 1e-9 of its peak (the sliding-mode
    control u amplifies those last-bit differences to ~1e-9 absolute)."""
    ssp = models / "ClosedLoop.ssp"
    ours = simulate_system(ssp, stop_time=10.0, step=1e-3, algorithm="jacobi",
                           parameter_set=scenario)
    names = [n for n in ours.dtype.names if n != "time"]
    theirs = ecos_run(variant_folder(ssp, scenario, tmp_path / "ssp"), 1e-3, 10000, names,
                      parameter_set=scenario)
    summed = simulate_system(ssp, stop_time=10.0, step=1e-3, algorithm="jacobi",
                             parameter_set=scenario, clock="summed")
    assert np.array_equal(theirs, as_table(summed, names))
    states = [n for n in names if n.startswith(("robot.q", "robot.dq", "controller.s", "controller.v"))]
    diff = np.abs(theirs - as_table(ours, names)).max(axis=0)
    assert diff[[names.index(n) for n in states]].max() <= 1e-9
    assert np.all(diff <= 1e-9 * np.maximum(1.0, np.abs(theirs).max(axis=0)))
    # not a loose match: Gauss-Seidel (exact feedthrough) differs from both
    gauss = simulate_system(ssp, stop_time=1.0, step=1e-3, parameter_set=scenario)
    assert np.abs(theirs[:1001] - as_table(gauss, names)).max() > 1e-4
    assert abs(ours["robot.q[1]"][-1] - 5.0) < 1e-3  # and it tracks q_d = 0.5 t


def test_native_loops_agree_with_ecos(tmp_path):
    """Native test FMUs with Real, Integer and Boolean connections: ecos and
    the master's Jacobi mode give identical values."""
    fmus = built_fmus()
    system = System("Native", [Component("int", fmus["Integrator"]), Component("g", fmus["Gain"]),
                               Component("a", fmus["Logic"]), Component("b", fmus["Logic"])],
                    [Connection("int.x", "g.u"), Connection("g.y", "int.u"),
                     Connection("a.count", "b.k"), Connection("a.odd", "b.flag")],
                    {"base": {"int.x0": 1.0, "g.k": -3.0}})
    ssp = write_ssp(system, tmp_path / "Native.ssp")
    ours = simulate_system(ssp, stop_time=1.0, step=0.01, algorithm="jacobi")
    names = [n for n in ours.dtype.names if n != "time"]
    types = {n: "Integer" for n in names if n.split(".")[1] in ("k", "count", "twice")}
    types.update({n: "Boolean" for n in names if n.split(".")[1] in ("flag", "odd", "negated")})
    theirs = ecos_run(ssp, 0.01, 100, names, types, parameter_set="base")
    assert np.array_equal(theirs, as_table(ours, names))
    assert ours["int.x"][-1] != 1.0 and ours["b.twice"][-1] > 0  # the values moved
