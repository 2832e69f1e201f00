"""The master runs FMI 3.0 co-simulation FMUs (issue #25, item 2): array
elements by their flat names, Float64/Int32/Boolean, fmi3 statuses,
terminateSimulation and a refused early return, mixed with FMI 2.0 FMUs in
one system (bit for bit the all-2.0 system of the same C maths), both step
loops and both algorithms; `info` of an FMI 3.0 FMU; untrusted FMI 3.0
archives; an SSP that references FMI 3.0 FMUs."""
import shutil
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description

from c_fmus import built_fmus
from test_untrusted_files import archive
from mgsta_cosim.cli import main
from mgsta_cosim.cosim import (Component, Connection, CoSimulationError, FmuLibrary, InputTable,
                               StoppedEarly, System, read_ssp, simulate, simulate_system,
                               write_ssp)
from mgsta_cosim.cosim.events import Event, Events
from mgsta_cosim.cosim.describe import describe
from mgsta_cosim.cosim.describe_text import format_description
from mgsta_cosim.cosim.instance import read_description
from mgsta_cosim.cosim.instance3 import flatten

LOOPS = ["python", "compiled"]
ALGORITHMS = ["gauss-seidel", "jacobi"]
H, STOP = 0.125, 1.0
K = 2.5  # the gains
U = {1: 1.0, 2: 7.0, 3: 3.0}  # i1.u and i3.u (ramps x = u t); the gain's unconnected u[2]


def fmus():
    return built_fmus()


def mixed():
    """i1, i3 (FMI 2.0 Integrators, x = u t) -> g (FMI 3.0 Gain3: y = K u on
    arrays of 3, u[2] unconnected at U[2]) -> j1 (FMI 3.0 Integrator3) and
    j3 (FMI 2.0 Integrator)."""
    f = fmus()
    comps = [Component("i1", f["Integrator"], {"u": U[1]}),
             Component("i3", f["Integrator"], {"u": U[3]}),
             Component("g", f["Gain3"], {"k": K, "u[2]": U[2]}),
             Component("j1", f["Integrator3"]), Component("j3", f["Integrator"])]
    conns = [Connection("i1.x", "g.u[1]"), Connection("i3.x", "g.u[3]"),
             Connection("g.y[1]", "j1.u"), Connection("g.y[3]", "j3.u")]
    return comps, conns


def all_fmi2():
    """The same system of FMI 2.0 FMUs only: the gain as three Gains g1..g3."""
    f = fmus()
    comps = [Component("i1", f["Integrator"], {"u": U[1]}),
             Component("i3", f["Integrator"], {"u": U[3]}),
             *[Component(f"g{e}", f["Gain"], {"k": K, **({"u": U[2]} if e == 2 else {})})
               for e in (1, 2, 3)],
             Component("j1", f["Integrator"]), Component("j3", f["Integrator"])]
    conns = [Connection("i1.x", "g1.u"), Connection("i3.x", "g3.u"),
             Connection("g1.y", "j1.u"), Connection("g3.y", "j3.u")]
    return comps, conns


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_array_elements_against_the_closed_form_in_both_loops(algorithm):
    comps, conns = mixed()
    runs = {loop: simulate(comps, conns, STOP, H, loop=loop, algorithm=algorithm)
            for loop in LOOPS}
    r = runs["python"]
    k = np.round(r["time"] / H)
    for e in (1, 3):
        assert np.allclose(r[f"g.u[{e}]"], U[e] * k * H, rtol=0, atol=1e-12)
        assert np.array_equal(r[f"g.y[{e}]"], K * r[f"g.u[{e}]"])  # y = k u, element by element
    assert np.all(r["g.u[2]"] == U[2]) and np.all(r["g.y[2]"] == K * U[2])  # held, never set
    # j = the Euler sum of h times its input K U t; Jacobi sets it from the
    # gain's output read before the gain's input was set: of the point before
    seen = np.maximum(k - (algorithm == "jacobi"), 0)
    expected = K * U[1] * H * H * seen * (seen - 1) / 2
    assert np.allclose(r["j1.x"], expected, rtol=1e-12, atol=1e-12)
    assert np.allclose(r["j3.x"], expected * U[3] / U[1], rtol=1e-12, atol=1e-12)
    assert r.dtype.names == runs["compiled"].dtype.names
    for name in r.dtype.names:  # the compiled loop bit for bit
        assert np.array_equal(r[name], runs["compiled"][name]), name


@pytest.mark.parametrize("loop", LOOPS)
@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_a_mixed_system_is_bit_for_bit_the_all_fmi2_system(loop, algorithm):
    three = simulate(*mixed(), STOP, H, loop=loop, algorithm=algorithm)
    two = simulate(*all_fmi2(), STOP, H, loop=loop, algorithm=algorithm)
    assert np.array_equal(three["time"], two["time"])
    pairs = {"j1.x": "j1.x", "j3.x": "j3.x", "i1.x": "i1.x",
             **{f"g.y[{e}]": f"g{e}.y" for e in (1, 2, 3)},
             **{f"g.u[{e}]": f"g{e}.u" for e in (1, 2, 3)}}
    for mine, twin in pairs.items():
        assert np.array_equal(three[mine], two[twin]), mine
    assert three["j1.x"][-1] > 0  # the run did carry values through


@pytest.mark.parametrize("loop", LOOPS)
def test_three_kinds_of_set_of_one_array_hold_each_others_elements(loop):
    """u[1] connected, u[2] from an input table, u[3] by an event: three
    transfers of one array, each setting the whole array from the held values."""
    f = fmus()
    comps = [Component("i1", f["Integrator"], {"u": U[1]}), Component("g", f["Gain3"], {"k": K})]
    table = InputTable(np.array([(0.0, 0.0), (1.0, 4.0)], dtype=[("time", float),
                                                                  ("g.u[2]", float)]))
    events = Events([Event(0.5, {"g.u[3]": 9.0})])
    r = simulate(comps, [Connection("i1.x", "g.u[1]")], STOP, H, loop=loop, inputs=table,
                 events=events)
    t = r["time"]
    assert np.allclose(r["g.y[1]"], K * U[1] * t, rtol=0, atol=1e-12)
    assert np.allclose(r["g.y[2]"], K * 4 * t, rtol=0, atol=1e-12)
    assert np.array_equal(r["g.y[3]"], np.where(t >= 0.5, K * 9.0, 0.0))


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_rates_and_a_library_with_fmi3_components(algorithm):
    """g and j1 step every 2nd point: the mixed system equals its all-2.0 twin
    (g1..g3 at rate 2) in both loops; a library's second run is its first."""
    rates3 = {"g": 2, "j1": 2}
    rates2 = {"g1": 2, "g2": 2, "g3": 2, "j1": 2}
    with FmuLibrary() as library:
        runs = [simulate(*mixed(), STOP, H, loop=loop, algorithm=algorithm, rates=rates3,
                         library=library) for loop in LOOPS + LOOPS]
    twin = simulate(*all_fmi2(), STOP, H, algorithm=algorithm, rates=rates2)
    for r in runs[1:]:
        for name in runs[0].dtype.names:
            assert np.array_equal(r[name], runs[0][name]), name
    for e in (1, 2, 3):
        assert np.array_equal(runs[0][f"g.y[{e}]"], twin[f"g{e}.y"])
    assert np.array_equal(runs[0]["j1.x"], twin["j1.x"]) and runs[0]["j1.x"][-1] > 0


def logic_system():
    """src (FMI 2.0 Logic) count -> l3.k, odd -> l3.flag and l3.mask[1]
    (l3: FMI 3.0 Logic3); l3.mask[2] stays at its start value false."""
    f = fmus()
    comps = [Component("src", f["Logic"]), Component("l3", f["Logic3"])]
    conns = [Connection("src.count", "l3.k"), Connection("src.odd", "l3.flag"),
             Connection("src.odd", "l3.mask[1]")]
    return comps, conns


@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_int32_and_boolean_scalars_and_arrays(algorithm):
    runs = {loop: simulate(*logic_system(), 1.0, 0.125, loop=loop, algorithm=algorithm)
            for loop in LOOPS}
    r = runs["python"]
    steps = np.round(r["time"] / 0.125)
    # src's outputs have no feedthrough: l3's inputs at t_k are src's of t_k (both algorithms)
    assert np.array_equal(r["src.count"], steps) and np.array_equal(r["l3.count"], steps)
    assert np.array_equal(r["l3.k"], steps) and np.array_equal(r["l3.twice"], 2 * steps)
    assert np.array_equal(r["l3.pair[1]"], steps) and np.array_equal(r["l3.pair[2]"], 2 * steps)
    assert np.array_equal(r["l3.odd"], steps % 2)
    assert np.array_equal(r["l3.negated"], 1 - steps % 2)
    assert np.array_equal(r["l3.inverted[1]"], 1 - steps % 2)
    assert np.all(r["l3.mask[2]"] == 0) and np.all(r["l3.inverted[2]"] == 1)
    for name in r.dtype.names:
        assert np.array_equal(r[name], runs["compiled"][name]), name


def faulty(loop, **values):
    """A run of Faulty3 with `values` set, over 1 s in steps of 0.25 s."""
    return simulate([Component("f", fmus()["Faulty3"], values)], [], 1.0, 0.25, loop=loop)


@pytest.mark.parametrize("loop", LOOPS)
@pytest.mark.parametrize("status,name", [(3, "fmi3Error"), (4, "fmi3Fatal")])
def test_a_failing_do_step_names_the_fmi3_status(loop, status, name):
    with pytest.raises(CoSimulationError) as info:
        faulty(loop, fail_at=0.4, fail_status=status)
    message = str(info.value)
    assert message.startswith(f"f: fmi3DoStep at t = 0.25 s returned {name}. FMU log: ")
    assert "failing on command at t = 0.25" in message and "\n" not in message
    assert not isinstance(info.value, StoppedEarly)
    assert list(info.value.result["time"]) == [0.0, 0.25]


@pytest.mark.parametrize("loop", LOOPS)
def test_a_discarded_do_step_stops_early(loop):
    with pytest.raises(StoppedEarly) as info:
        faulty(loop, fail_at=0.6, fail_status=2)
    assert "f: fmi3DoStep at t = 0.5 s returned fmi3Discard" in str(info.value)
    assert list(info.value.result["time"]) == [0.0, 0.25, 0.5]


@pytest.mark.parametrize("loop", LOOPS)
def test_a_failing_get_names_fmi3_get_float64(loop):
    with pytest.raises(CoSimulationError) as info:
        faulty(loop, fail_at=0.5, fail_in=2)
    assert str(info.value).startswith("f: fmi3GetFloat64 at t = 0.5 s returned fmi3Error")


@pytest.mark.parametrize("loop", LOOPS)
@pytest.mark.parametrize("end_at,last", [(0.5, 0.5), (0.6, 0.5)])
def test_terminate_simulation_ends_the_run_as_fmi2_asked_to_stop(loop, end_at, last):
    """end_at on a point: fmi3OK with terminateSimulation, that row is kept;
    inside a step: fmi3Discard with it, the run ends at the point before."""
    with pytest.warns(UserWarning, match=rf"f asked to stop at t = {end_at:g} s "
                                         rf"\(terminateSimulation\)"):
        r = faulty(loop, end_at=end_at)
    assert r["time"][-1] == last
    assert np.array_equal(r["f.y"], r["time"])  # y = t to the end


@pytest.mark.parametrize("loop", LOOPS)
def test_an_early_return_is_refused_in_one_line(loop):
    with pytest.raises(CoSimulationError) as info:
        faulty(loop, early_at=0.6)
    message = str(info.value)
    assert message.startswith("f: fmi3DoStep at t = 0.5 s returned early at t = 0.6 s, which "
                              "the master does not allow (earlyReturnAllowed = false)")
    assert "\n" not in message and not isinstance(info.value, StoppedEarly)


def test_info_shows_the_fmi3_version_and_the_arrays_shapes():
    info = describe(fmus()["Logic3"])
    assert info["fmiVersion"] == "3.0" and info["platforms"] == ["x86_64-linux"]
    shapes = {v["name"]: (v["type"], v["shape"]) for v in info["variables"]}
    assert shapes["pair"] == ("Int32", [2]) and shapes["mask"] == ("Boolean", [2])
    assert shapes["k"] == ("Int32", []) and shapes["flag"] == ("Boolean", [])
    text = format_description(info)
    assert "fmiVersion: 3.0" in text and "instantiationToken: {test-Logic3}" in text
    rows = {line.split()[0]: line.split() for line in text.splitlines()[-10:]}
    assert rows["mask"][:6] == ["mask", "input", "discrete", "Boolean[2]", "-", "false,false"]
    assert rows["pair"][3] == "Int32[2]"
    gain = format_description(describe(fmus()["Gain3"]))
    assert "sources: yes" in gain  # sources/buildDescription.xml


def test_unsupported_fmi3_types_are_refused_where_used_and_ignored_otherwise(tmp_path):
    """A Float32 output added to Gain3's description: connecting or recording
    it is one line; unused, the FMU runs."""
    source = fmus()["Gain3"]
    with zipfile.ZipFile(source) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    md = entries["modelDescription.xml"].decode()
    md = md.replace("</ModelVariables>", '<Float32 name="f" valueReference="10" '
                    'causality="output" variability="continuous"/></ModelVariables>')
    md = md.replace("<InitialUnknown", '<Output valueReference="10"/><InitialUnknown', 1)
    fmu = tmp_path / "Gain3f.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        for name, data in {**entries, "modelDescription.xml": md.encode()}.items():
            z.writestr(name, data)
    comps = [Component("g", fmu), Component("j", fmus()["Integrator"])]
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, [Connection("g.f", "j.u")], 1.0, 0.5)
    assert str(info.value) == ("connection g.f -> j.u: only Real, Integer and Boolean can be "
                               "connected")
    with pytest.raises(CoSimulationError) as info:
        simulate(comps, [], 1.0, 0.5, record=["g.f"])
    assert str(info.value) == "record: g.f is Float32, only Real, Integer and Boolean can be recorded"
    r = simulate(comps, [Connection("g.y[1]", "j.u")], 1.0, 0.5)
    assert "g.f" not in r.dtype.names and "g.y[3]" in r.dtype.names


def test_an_ssp_references_fmi3_fmus_by_element_connectors(tmp_path):
    comps, conns = mixed()
    ssp = write_ssp(System("Mixed", comps, conns), tmp_path / "Mixed.ssp")
    system = read_ssp(ssp)
    try:
        assert system.problems == []
        assert {c.target for c in system.connections} == {"g.u[1]", "g.u[3]", "j1.u", "j3.u"}
    finally:
        system.unpacked.cleanup()
    given = {f"{c.name}.{v}": value for c in comps for v, value in c.start_values.items()}
    assert "g.u[2]" in given  # an element set by its name
    from_ssp = simulate_system(ssp, STOP, H, start_values=given)
    direct = simulate(comps, conns, STOP, H)
    for name in direct.dtype.names:
        assert np.array_equal(from_ssp[name], direct[name]), name


# --- untrusted FMI 3.0 archives ------------------------------------------------------------------

def gain3_entries():
    with zipfile.ZipFile(fmus()["Gain3"]) as z:
        return [(n, z.read(n)) for n in z.namelist()]


def rewritten(tmp_path, name, entries):
    """The zip tmp_path/name of the (name, bytes) pairs `entries` (duplicates allowed)."""
    return archive(tmp_path / name, entries)


def refusal(fmu) -> str:
    with pytest.raises(CoSimulationError) as info:
        simulate([Component("g", fmu)], [], 1.0, 0.5)
    message = str(info.value)
    assert "\n" not in message
    return message


def test_hostile_fmi3_archives_are_one_line(tmp_path, private_tmp):
    good = gain3_entries()
    icons = "terminalsAndIcons/terminalsAndIcons.xml"
    build = "sources/buildDescription.xml"
    twice = rewritten(tmp_path, "twice.fmu", good + [(icons, b"<again/>")])
    assert refusal(twice) == (f"g: cannot load twice.fmu: the archive holds {icons} more than "
                              f"once")
    twice = rewritten(tmp_path, "twice2.fmu", good + [(build, b"<again/>")])
    assert refusal(twice).endswith(f"the archive holds {build} more than once")
    # a damaged terminalsAndIcons entry (its data overwritten, its CRC kept)
    damaged = tmp_path / "damaged.fmu"
    shutil.copy(fmus()["Gain3"], damaged)
    data = bytearray(damaged.read_bytes())
    with zipfile.ZipFile(damaged) as z:
        info = z.getinfo(icons)
    start = info.header_offset + 30 + len(info.filename.encode()) + len(info.extra)
    data[start:start + 8] = b"\xff" * 8
    damaged.write_bytes(bytes(data))
    assert "a damaged zip archive" in refusal(damaged)
    md = dict(good)["modelDescription.xml"].decode()
    binary = [(n, d) for n, d in good if n.startswith("binaries/")]
    linux64 = rewritten(tmp_path, "linux64.fmu", [("modelDescription.xml", md.encode())] + [
        (n.replace("x86_64-linux", "linux64"), d) for n, d in binary])
    assert refusal(linux64).endswith("no binary for x86_64-linux (binaries/x86_64-linux/Gain3.so); "
                                     "it has binaries for: linux64")
    me = md.replace("<CoSimulation", "<ModelExchange").replace(
        ' canHandleVariableCommunicationStepSize="true"', "")
    only_me = rewritten(tmp_path, "me.fmu", [("modelDescription.xml", me.encode())] + binary)
    assert refusal(only_me).endswith("it is a Model Exchange FMU, the master needs co-simulation")
    evil = md.replace('modelIdentifier="Gain3"', 'modelIdentifier="../Gain3"')
    named = rewritten(tmp_path, "evil.fmu", [("modelDescription.xml", evil.encode())] + binary)
    assert refusal(named).endswith("modelIdentifier '../Gain3' is not a plain C identifier")
    big = rewritten(tmp_path, "big.fmu", good + [("terminalsAndIcons/big.png", bytes(1 << 20))])
    with pytest.raises(CoSimulationError) as info:
        read_description(big, limit=1 << 19)
    assert "more than the limit of 524288 bytes" in str(info.value)
    assert list(private_tmp.iterdir()) == []  # nothing left unpacked


def test_an_fmi3_entry_that_climbs_out_is_never_written(tmp_path, private_tmp):
    climbing = rewritten(tmp_path, "climb.fmu", gain3_entries() + [
        ("terminalsAndIcons/../../escaped.txt", b"x")])
    r = simulate([Component("g", climbing, {"k": 2.0, "u[1]": 1.0})], [], 1.0, 0.5)
    assert np.all(r["g.y[1]"] == 2.0)
    assert not list(tmp_path.parent.rglob("escaped.txt")) and list(private_tmp.iterdir()) == []


def test_a_2d_array_is_flattened_row_major_with_1_based_names(tmp_path):
    md = ('<?xml version="1.0"?><fmiModelDescription fmiVersion="3.0" modelName="M" '
          'instantiationToken="{m}"><CoSimulation modelIdentifier="M"/><ModelVariables>'
          '<Float64 name="time" valueReference="0" causality="independent" '
          'variability="continuous"/>'
          '<Float64 name="A" valueReference="1" causality="parameter" variability="tunable" '
          'start="11 12 13 21 22 23"><Dimension start="2"/><Dimension start="3"/></Float64>'
          '<Int32 name="n" valueReference="2" causality="output" variability="discrete"/>'
          '</ModelVariables><ModelStructure><Output valueReference="2"/></ModelStructure>'
          '</fmiModelDescription>')
    fmu = archive(tmp_path / "M.fmu", [("modelDescription.xml", md.encode())])
    elements = flatten(read_model_description(str(fmu)))
    names = [e.name for e in elements]
    assert names == ["time", "A[1,1]", "A[1,2]", "A[1,3]", "A[2,1]", "A[2,2]", "A[2,3]", "n"]
    a = [e for e in elements if e.name.startswith("A")]
    assert [e.index for e in a] == list(range(6)) and {e.size for e in a} == {6}
    # row-major: element [i,j] is the (3 (i - 1) + j)-th start value, written "ij"
    assert all(e.start == e.name[2] + e.name[4] for e in a)
    assert {e.valueReference for e in a} == {1} and {e.type for e in a} == {"Real"}
    assert elements[-1].type == "Integer" and elements[-1].causality == "output"


def test_the_command_line_describes_and_simulates_fmi3_fmus(tmp_path, capsys):
    """`info` of an FMI 3.0 FMU; `simulate` of an SSP with FMI 3.0 components,
    an array element set with --set, its CSV columns the element names."""
    assert main(["info", str(fmus()["Gain3"])]) == 0
    text = capsys.readouterr().out
    assert "fmiVersion: 3.0" in text and "Float64[3]" in text
    comps, conns = mixed()
    ssp = write_ssp(System("Mixed", comps, conns), tmp_path / "Mixed.ssp")
    out = tmp_path / "out.csv"
    sets = [f"--set={c.name}.{v}={value}" for c in comps for v, value in c.start_values.items()]
    assert main(["simulate", str(ssp), "--stop-time", str(STOP), "--step", str(H), *sets,
                 "--out", str(out)]) == 0
    header = out.read_text().splitlines()[0].split(",")
    assert header[:9] == ["time", "i1.u", "i1.x", "i3.u", "i3.x", "g.u[1]", "g.u[2]", "g.u[3]",
                          "g.y[1]"]
    table = np.genfromtxt(out, delimiter=",", names=True, deletechars="")
    direct = simulate(comps, conns, STOP, H)
    for name in ("g.y[1]", "g.y[2]", "j1.x", "j3.x"):
        assert np.array_equal(table[name], direct[name]), name
