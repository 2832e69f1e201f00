"""The explicit controller's step warning (issue 22, item 4): a doStep whose
sample period sample_steps x step is not h runs the explicit law at the
host's period; the first such doStep of an instance is fmi2Warning with
one warning logged ("logStatusWarning"), the same text in both twins;
none at h, none in the implicit modes (they refuse), none in the paper
run; fmi2Reset re-arms it, an FMU state does not."""
import fmpy
from fmpy.fmi1 import FMICallException
import pytest

from hosts.fmu_driver import STATUS, Driven
from mgsta_cosim import study
from mgsta_cosim.cosim import instance as cosim_instance
from mgsta_cosim.fmus import CONTROLLER, CONTROLLER_NATIVE

TWINS = [CONTROLLER, CONTROLLER_NATIVE]
AT_16_MS = ("fmi2DoStep: communication step 0.016 s times sample_steps 1 is 0.016 s, not "
            "h = 0.001 s: the explicit law runs at the host's sample period; set the host's "
            "step to h / sample_steps = 0.001 s (or h to the period)")


def _simulate(fmu, **options):
    """fmpy.simulate_fmu of the controller alone; the (status, category,
    message) of every log message."""
    messages = []

    def logger(env, name, status, category, message):
        messages.append((status, category.decode(), message.decode()))

    fmpy.simulate_fmu(str(fmu), logger=logger, **options)
    return messages


@pytest.mark.parametrize("name", TWINS)
def test_fmpy_default_step_warns_once(models, name):
    # FMPy doubles the DefaultExperiment's 1 ms until at most 1000 steps: 16 ms over 10 s
    messages = _simulate(models / f"{name}.fmu", stop_time=10.0)
    assert messages == [(1, "logStatusWarning", AT_16_MS)]   # 1 = fmi2Warning, 625 steps


@pytest.mark.parametrize("name", TWINS)
def test_fmpy_told_the_step_is_silent(models, name):
    assert _simulate(models / f"{name}.fmu", stop_time=10.0, output_interval=1e-3) == []


def _do_step(inst, t, h):
    """fmi2DoStep's status name (fmpy raises on worse than fmi2Warning only)."""
    try:
        return STATUS[inst.slave.fmi2DoStep(inst.slave.component, t, h, 1)]
    except FMICallException as exc:
        return STATUS[exc.status]


def _warnings(inst):
    return [text for status, text in inst.log if status == "warning"]


@pytest.mark.parametrize("n,h,h_c,warned", [
    (1, 1e-3, 2e-3, True), (1, 1e-3, 1e-3, False), (1, 2e-3, 2e-3, False),
    (5, 5e-3, 1e-3, False), (5, 1e-3, 1e-3, True), (2, 1e-3, 5e-4, False),
    (1, 1e-3, 1e-3 * (1 + 2e-9), True), (1, 1e-3, 1e-3 * (1 + 5e-10), False)])
def test_the_rule_is_n_times_the_step_equals_h(models, n, h, h_c, warned):
    texts, statuses = [], []
    for name in TWINS:
        inst = Driven(models / f"{name}.fmu", name).initialize(sample_steps=n, h=h)
        statuses.append([_do_step(inst, k * h_c, h_c) for k in range(12)])
        texts.append(_warnings(inst))
        assert inst.errors() == []
        inst.close()
    assert texts[0] == texts[1] and statuses[0] == statuses[1]
    assert len(texts[0]) == (1 if warned else 0)
    assert statuses[0] == (["warning"] if warned else ["ok"]) + ["ok"] * 11


@pytest.mark.parametrize("discretization", [2, 3])
def test_implicit_modes_refuse_and_do_not_warn(models, discretization):
    for name in TWINS:
        inst = Driven(models / f"{name}.fmu", name).initialize(discretization=discretization)
        assert _do_step(inst, 0.0, 2e-3) == "error"
        assert _do_step(inst, 0.0, 1e-3) == "ok"
        assert _warnings(inst) == []
        inst.close()


@pytest.mark.parametrize("name", TWINS)
def test_once_per_instance_reset_rearms_state_does_not(models, name):
    inst = Driven(models / f"{name}.fmu", name).initialize()
    state = inst.slave.getFMUstate()
    assert _do_step(inst, 0.0, 0.016) == "warning"
    inst.slave.setFMUstate(state)        # back to before the warning: still warned
    assert _do_step(inst, 0.0, 0.016) == "ok"
    assert _warnings(inst) == [AT_16_MS]
    inst.slave.freeFMUstate(state)
    inst.slave.reset()
    inst.slave.setupExperiment(startTime=0.0)
    inst.slave.enterInitializationMode()
    inst.slave.exitInitializationMode()
    assert _do_step(inst, 0.0, 0.016) == "warning"
    assert _warnings(inst) == [AT_16_MS, AT_16_MS]
    assert inst.errors() == []
    inst.close()


@pytest.mark.parametrize("fmus", ["python", "native"])
def test_paper_run_logs_no_warning(models, monkeypatch, fmus):
    made = []
    init = cosim_instance.FmuInstance.__init__

    def record(self, *args, **kwargs):
        init(self, *args, **kwargs)
        made.append(self)

    monkeypatch.setattr(cosim_instance.FmuInstance, "__init__", record)
    result = study.run(models, "paper", stop_time=0.5, fmus=fmus)
    assert result.error is None and len(made) == 3 and len(result.data) == 501
    assert [m for inst in made for m in inst.log] == []
