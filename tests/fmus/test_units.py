"""Every Real of every project FMU declares its unit (FMI 2.0
UnitDefinitions), the units follow from the physics of (eq:rob) and
(eq:GSTA), the twins agree, and every FMU has the paper's
DefaultExperiment; FMPy, as another tool, sees them.

The modelDescriptions are parsed here with zipfile and ElementTree; the
expected base-unit exponents are composed from the SI definitions
(N = kg m/s^2, J = N m, W = J/s, V = W/A, Ohm = V/A), not read from the
project's table."""
import re
import zipfile
from collections import Counter
from xml.etree import ElementTree as ET

import fmpy
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

TWINS = {"OmniRobot": "OmniRobotNative", "MGSTAController": "MGSTAControllerNative",
         "Reference": "ReferenceNative"}
FMUS = [*TWINS, *TWINS.values()]
BASES = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def exponents(**powers) -> dict:
    return {base: power for base, power in powers.items() if power}


def times(a: dict, b: dict, sign: int = 1) -> dict:
    """The exponents of the product a * b**sign."""
    out = Counter(a)
    for base, power in b.items():
        out[base] += sign * power
    return {base: power for base, power in out.items() if power}


NEWTON = exponents(kg=1, m=1, s=-2)
JOULE = times(NEWTON, exponents(m=1))
WATT = times(JOULE, exponents(s=1), -1)
VOLT = times(WATT, exponents(A=1), -1)
SYMBOLS = {"kg": exponents(kg=1), "m": exponents(m=1), "s": exponents(s=1), "A": exponents(A=1),
           "rad": exponents(rad=1), "N": NEWTON, "V": VOLT,
           "Ohm": times(VOLT, exponents(A=1), -1)}


def si(powers: dict) -> dict:
    """`powers` with rad = 1 (SI: an angle is m/m)."""
    return {base: power for base, power in powers.items() if base != "rad"}


def parse_unit(name: str) -> dict:
    """Exponents of a unit in Modelica syntax ("N.m/A", "kg.m2", "1/s2", "1")."""
    numerator, _, denominator = name.partition("/")
    total = {}
    for part, sign in ((numerator, 1), (denominator, -1)):
        for factor in filter(None, part.split(".")):
            if factor == "1":
                continue
            symbol, power = re.fullmatch(r"([A-Za-z]+)(-?\d*)", factor).groups()
            for _ in range(int(power or 1)):
                total = times(total, SYMBOLS[symbol], sign)
    return total


def description(models, name):
    """The root element of the FMU's modelDescription.xml."""
    with zipfile.ZipFile(models / f"{name}.fmu") as z:
        return ET.fromstring(z.read("modelDescription.xml"))


def declared(root) -> dict:
    """Unit name -> exponents of its BaseUnit (absent attributes are 0)."""
    units = {}
    for unit in root.iterfind("UnitDefinitions/Unit"):
        base = unit.find("BaseUnit")
        assert unit.get("name") not in units, f"unit {unit.get('name')} defined twice"
        units[unit.get("name")] = {b: int(base.get(b)) for b in BASES if int(base.get(b, "0"))}
        assert float(base.get("factor", "1")) == 1 and float(base.get("offset", "0")) == 0
    return units


def real_units(root) -> dict:
    """Variable name -> the unit attribute of its <Real> (Reals only)."""
    return {var.get("name"): var.find("Real").get("unit")
            for var in root.iterfind("ModelVariables/ScalarVariable") if var.find("Real") is not None}


@pytest.fixture(scope="module")
def dims(models):
    """FMU name -> variable name -> exponents of its unit."""
    out = {}
    for name in FMUS:
        root = description(models, name)
        units = declared(root)
        out[name] = {var: units[unit] for var, unit in real_units(root).items()}
    return out


@pytest.mark.parametrize("name", FMUS)
def test_every_real_declares_a_defined_unit(models, name):
    root = description(models, name)
    units = declared(root)
    reals = real_units(root)
    assert reals
    missing = [var for var, unit in reals.items() if unit is None]
    assert not missing, f"{name}: Reals without a unit: {missing}"
    undefined = {unit for unit in reals.values() if unit not in units}
    assert not undefined, f"{name}: units used but not defined: {undefined}"
    assert set(units) == set(reals.values()), "UnitDefinitions holds exactly the units used"


@pytest.mark.parametrize("name", FMUS)
def test_base_unit_exponents_match_the_si_definitions(models, name):
    units = declared(description(models, name))
    assert len(units) >= 4
    for unit, powers in units.items():
        assert powers == parse_unit(unit), unit


def test_the_si_derived_units_by_hand(models):
    units = declared(description(models, "OmniRobot"))
    assert units["V"] == {"kg": 1, "m": 2, "s": -3, "A": -1}
    assert units["N"] == {"kg": 1, "m": 1, "s": -2}
    assert units["Ohm"] == {"kg": 1, "m": 2, "s": -3, "A": -2}
    assert units["N.m"] == {"kg": 1, "m": 2, "s": -2}
    assert units["1"] == {}


def test_known_variables_have_their_physical_units(models):
    robot = real_units(description(models, "OmniRobot"))
    assert [robot[f"q[{i}]"] for i in (1, 2, 3)] == ["m", "m", "rad"]
    assert [robot[f"dq[{i}]"] for i in (1, 2, 3)] == ["m/s", "m/s", "rad/s"]
    assert {robot[f"nu[{i}]"] for i in (1, 2, 3, 4)} == {"V"}
    assert [robot[f"w[{i}]"] for i in (1, 2, 3)] == ["N", "N", "N.m"]
    assert (robot["m1"], robot["J1"], robot["Jm"], robot["r"]) == ("kg", "kg.m2", "kg.m2", "m")
    assert (robot["ka"], robot["ra"], robot["re"]) == ("N.m/A", "Ohm", "1")
    assert [robot[f"fv[{i}]"] for i in (1, 2, 3)] == ["kg/s", "kg/s", "kg.m2/s"]  # the paper's
    assert (robot["w_freq[1]"], robot["w_phase[1]"], robot["payload_time"]) == ("rad/s", "rad", "s")
    controller = real_units(description(models, "MGSTAController"))
    assert [controller[f"s[{i}]"] for i in (1, 2, 3)] == ["m/s", "m/s", "rad/s"]
    assert {controller[f"nu[{i}]"] for i in (1, 2, 3, 4)} == {"V"}
    assert (controller["Theta[1]"], controller["h"], controller["p"]) == ("1/s", "s", "1")
    reference = real_units(description(models, "Reference"))
    assert [reference[f"qd[{i}]"] for i in (1, 2, 3)] == ["m", "m", "rad"]
    assert (reference["radius"], reference["omega"]) == ("m", "rad/s")


def test_units_follow_the_equations(dims):
    """Dimensional analysis of (eq:rob) and (eq:GSTA), channel by channel,
    with rad = 1 as in SI (a torque N m drives an angle: J theta'' = tau)."""
    r = {var: si(powers) for var, powers in dims["OmniRobot"].items()}
    c = {var: si(powers) for var, powers in dims["MGSTAController"].items()}
    second = exponents(s=1)
    for i in (1, 2, 3):
        # q' = dq; M q'' = forces (w, friction); s = Theta (q - qd) + (dq - dqd)
        assert times(r[f"q[{i}]"], second, -1) == r[f"dq[{i}]"]
        force = r[f"w[{i}]"]
        assert r[f"fd[{i}]"] == r[f"w_amp[{i}]"] == force
        assert times(r[f"fv[{i}]"], r[f"dq[{i}]"]) == force
        assert times(c[f"Mn[{i}]"], times(c[f"dq[{i}]"], second, -1)) == force
        assert times(c[f"Theta[{i}]"], c[f"q[{i}]"]) == c[f"s[{i}]"] == c[f"dq[{i}]"]
        # v has the units of s' (u = -k1 phi1(s) + b G0^-1 v); v' = -k2 phi2(s)
        assert times(c[f"s[{i}]"], second, -1) == c[f"v[{i}]"] == c[f"v0[{i}]"]
        assert times(c["k2"], c[f"s[{i}]"]) == times(c[f"v[{i}]"], second, -1)
        # G0 u = (kan ren / ran) Mn^-1 R^T u is an acceleration, as v
        gain = times(times(c["kan"], c["ren"]), c["ran"], -1)
        assert times(times(gain, c[f"u[{i}]"]), c[f"Mn[{i}]"], -1) == c[f"v[{i}]"]
    # u = E nu with E = (1/r) [[1 1 1 1], [1 -1 1 -1], [L -L -L L]]
    for i in (1, 2):
        assert c[f"u[{i}]"] == times(c["nu[1]"], c["r"], -1)
    assert c["u[3]"] == times(times(c["nu[1]"], c["L"]), c["r"], -1)
    # the robot's input gain ka re / ra turns volts into N m
    assert times(times(times(r["ka"], r["re"]), r["ra"], -1), r["nu[1]"]) == r["w[3]"]


@pytest.mark.parametrize("python", TWINS)
def test_twins_declare_the_same_units(models, python):
    a, b = description(models, python), description(models, TWINS[python])
    assert real_units(a) == real_units(b)
    assert declared(a) == declared(b) and declared(a)


@pytest.mark.parametrize("name", FMUS)
def test_integers_have_no_unit_and_say_what_they_are(models, name):
    integers = [var for var in description(models, name).iterfind("ModelVariables/ScalarVariable")
                if var.find("Integer") is not None]
    assert integers
    for var in integers:
        assert var.find("Integer").get("unit") is None  # FMI 2.0 has none for Integers
        assert "no unit" in var.get("description", ""), var.get("name")


@pytest.mark.parametrize("name", FMUS)
def test_default_experiment_is_the_papers(models, name):
    experiment = description(models, name).find("DefaultExperiment")
    assert experiment is not None
    assert float(experiment.get("startTime")) == 0.0
    assert float(experiment.get("stopTime")) == 10.0
    assert float(experiment.get("stepSize")) == 1e-3


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_sees_the_units_and_the_default_experiment(models, name):
    md = read_model_description(str(models / f"{name}.fmu"))
    assert validate_fmu(str(models / f"{name}.fmu")) == []
    expected = real_units(description(models, name))
    assert {v.name: v.unit for v in md.modelVariables if v.type == "Real"} == expected
    assert {u.name for u in md.unitDefinitions} == set(expected.values())
    experiment = md.defaultExperiment
    assert (float(experiment.startTime), float(experiment.stopTime),
            float(experiment.stepSize)) == (0.0, 10.0, 1e-3)


def test_fmpy_runs_the_default_experiment_when_given_no_times(models):
    """FMPy takes stop time and step from the DefaultExperiment: the native
    reference runs to 10 s on a 1 ms grid, q_d1 = 0.5 t."""
    result = fmpy.simulate_fmu(str(models / "ReferenceNative.fmu"))
    assert result["time"][0] == 0.0 and result["time"][-1] == pytest.approx(10.0, abs=1e-12)
    steps = result["time"] / 1e-3
    assert abs(steps - steps.round()).max() < 1e-6  # output points on the 1 ms grid
    assert result["qd[1]"][-1] == pytest.approx(5.0, abs=1e-12)
