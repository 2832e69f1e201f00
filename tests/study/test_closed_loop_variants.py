"""Each scenario of ClosedLoopNative.ssp is an SSP 1.0 variant (<scenario>.ssd,
SystemStructure.ssd = paper) that three engines run alike: our master
selecting it by name equals study.run bit for bit; ecos on it (as the
SystemStructure.ssd of an unpacked copy) equals our Jacobi on ecos's summed
clock bit for bit; libcosim, given the variant's .ssd and no step (the OSP
annotation's), stays within 1e-10 of our Jacobi (the states absolutely,
every value relative to its peak)."""
import zipfile

import numpy as np
import pytest

from ecos_env import load_ecospy, variant_folder
from mgsta_cosim import study
from mgsta_cosim.cosim import simulate_system
from mgsta_cosim.study.closed_loop import SCENARIOS

H, N = 1e-3, 10000
pytestmark = pytest.mark.slow


def table(data, names):
    return np.column_stack([data[n] for n in names])


@pytest.fixture(scope="module")
def ours(models):
    """scenario -> our Jacobi run of its variant, 10 s at 1 ms (master's clock t_k = k h)."""
    ssp = models / "ClosedLoopNative.ssp"
    return {s: simulate_system(ssp, N * H, H, algorithm="jacobi", parameter_set=s)
            for s in SCENARIOS}


def test_each_variant_binds_its_scenario_alone(models):
    with zipfile.ZipFile(models / "ClosedLoopNative.ssp") as z:
        ssds = sorted(n for n in z.namelist() if n.endswith(".ssd"))
        assert ssds == sorted(["SystemStructure.ssd"] + [f"{s}.ssd" for s in SCENARIOS
                                                         if s != "paper"])
        for ssd in ssds:
            text = z.read(ssd).decode()
            assert text.count("<ssd:ParameterBinding ") == 3  # one per component
            assert 'baseStepSize="0.001"' in text


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_a_variant_in_our_master_is_study_run_bit_for_bit(models, ours, scenario):
    run = study.run(models, scenario, fmus="native", algorithm="jacobi")
    names = list(run.data.dtype.names)
    assert run.error is None and names == list(ours[scenario].dtype.names)
    assert np.array_equal(table(run.data, names), table(ours[scenario], names))


def test_the_scenarios_differ(ours):
    final = {s: ours[s]["robot.q[1]"][-1] for s in SCENARIOS}
    assert len(set(final.values())) == 4


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_ecos_on_each_variant_equals_ours(models, tmp_path, scenario):
    try:
        ecospy = load_ecospy()
    except (ImportError, OSError) as exc:
        pytest.skip(f"the ecos engine cannot load: {exc}")
    ssp = models / "ClosedLoopNative.ssp"
    summed = simulate_system(ssp, N * H, H, algorithm="jacobi", parameter_set=scenario,
                             clock="summed")
    names = [n for n in summed.dtype.names if n != "time"]
    ecospy.EcosLib.set_log_level("warn")
    sim = ecospy.EcosSimulation(ssp_path=str(variant_folder(ssp, scenario, tmp_path / "v")),
                                step_size=H)
    try:
        assert sim.init(parameter_set=scenario)  # ecos applies a binding by its set's name
        readers = [n.replace(".", "::", 1) for n in names]
        rows = [[sim.get_real(r) for r in readers]]
        for _ in range(N):
            sim.step()
            rows.append([sim.get_real(r) for r in readers])
        sim.terminate()
    finally:
        sim.free()
    assert np.array_equal(np.array(rows), table(summed, names))


def libcosim_run(ssd, names):
    """Every variable of `names` (instance.variable) after each of N steps of
    libcosim on the .ssd file `ssd` (its step from the OSP annotation)."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(ssd))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    columns: dict = {}  # slave index -> ([value reference], [column])
    for j, name in enumerate(names):
        instance, variable = name.split(".", 1)
        index = execution.slave_index_from_instance_name(instance)
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        columns.setdefault(index, ([], []))
        columns[index][0].append(refs[variable])
        columns[index][1].append(j)
    rows = np.empty((N, len(names)))
    for k in range(N):
        assert execution.step()
        for index, (refs, at) in columns.items():
            rows[k, at] = observer.last_real_values(index, refs)
    assert execution.status().current_time == N * 1_000_000  # ns: 1 ms steps, none given
    return rows


def libcosim_expected(data):
    """What libcosim's last-value observer reports after each step, from our
    Jacobi table `data`: it samples right after the step, before the
    transfer, so an input, and the sliding variable controller.s computed
    from the inputs, holds the value of the step's start (our previous row;
    we record after the transfer), controller.nu the value then transferred
    (our robot.nu), every other output our row; controller.u (fed through
    from the inputs) has no counterpart and is left out."""
    names, columns = [], []
    for name in data.dtype.names:
        if name == "time" or name.startswith("controller.u["):
            continue
        names.append(name)
        if name.startswith(("robot.nu[", "robot.w[", "controller.q", "controller.dq",
                            "controller.s[")):
            columns.append(data[name][:-1])
        elif name.startswith("controller.nu["):
            columns.append(data[name.replace("controller", "robot", 1)][1:])
        else:
            columns.append(data[name][1:])
    return names, np.column_stack(columns)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_libcosim_on_each_variant_is_our_jacobi_within_1e_10(models, ours, tmp_path, scenario):
    try:
        from libcosimpy import CosimExecution
    except (ImportError, OSError) as exc:
        pytest.skip(f"libcosim cannot load: {exc}")
    assert CosimExecution
    folder = variant_folder(models / "ClosedLoopNative.ssp", "paper", tmp_path / "ssp")
    ssd = folder / ("SystemStructure.ssd" if scenario == "paper" else f"{scenario}.ssd")
    names, expected = libcosim_expected(ours[scenario])
    diff = np.abs(libcosim_run(ssd, names) - expected).max(axis=0)
    # libcosim's clock (integer ns) evaluates q_d(t), w(t) at times an ulp or so
    # off ours: measured, the states within 6e-12, every value within 1.3e-10
    # of our Jacobi's (the voltages nu, ~10 V; 1.2e-11 of their peak)
    states = [j for j, n in enumerate(names) if n.startswith(("robot.q", "robot.dq",
                                                               "controller.v"))]
    assert diff[states].max() <= 1e-10, (scenario, diff[states].max())
    assert np.all(diff <= 1e-10 * np.maximum(1.0, np.abs(expected).max(axis=0))), (
        scenario, names[int(diff.argmax())], diff.max())
