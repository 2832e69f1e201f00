"""One unpack, one parse and one loaded binary per FMU file of a run
(RunFmus, read_archive's cache): the rows are those of instances loaded
each from a file of its own (as before), bit for bit, the instances stay
independent, fmi2Fatal of one corrupts its binary for its siblings, and an
FMU that may be instantiated only once per process still gets a copy per
instance."""
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from c_fmus import built_fmus
from mgsta_cosim.cosim import Component, Connection, CoSimulationError, simulate
from mgsta_cosim.cosim import instance as instance_module

H = 1e-3
K = [0.5 + 0.05 * i for i in range(15)]


@pytest.fixture(scope="module")
def fmus():
    return built_fmus()


@pytest.fixture
def counted(monkeypatch):
    """Count fmpy's parses and unpacks of FMU files (read_archive's cache emptied)."""
    counts = {"parsed": 0, "unpacked": 0}
    parse, unpack = instance_module.read_model_description, instance_module.extract

    def parsing(*args, **kwargs):
        counts["parsed"] += 1
        return parse(*args, **kwargs)

    def unpacking(*args, **kwargs):
        counts["unpacked"] += 1
        return unpack(*args, **kwargs)

    monkeypatch.setattr(instance_module, "_READ", {})
    monkeypatch.setattr(instance_module, "read_model_description", parsing)
    monkeypatch.setattr(instance_module, "extract", unpacking)
    return counts


def chain(integrator: Path, gains: list[Path]):
    """int -> g1 -> ... -> g15, the last fed back into int (gain i of file gains[i])."""
    names = [f"g{i}" for i in range(1, 16)]
    comps = [Component("int", integrator, {"x0": 1.0})] + [
        Component(g, fmu, {"k": k}) for g, fmu, k in zip(names, gains, K)]
    sources = ["int.x"] + [f"{g}.y" for g in names]
    links = [Connection(src, f"{g}.u") for src, g in zip(sources, names)]
    return comps, links + [Connection("g15.y", "int.u")]


def same_rows(a, b):
    return a.dtype == b.dtype and a.tobytes() == b.tobytes()


def copies(fmu: Path, folder: Path, n: int) -> list[Path]:
    """`n` copies of the file `fmu` in `folder` (each a file of its own)."""
    folder.mkdir(exist_ok=True)
    return [Path(shutil.copy(fmu, folder / f"{fmu.stem}{i}.fmu")) for i in range(n)]


def test_one_file_of_fifteen_instances_is_parsed_and_unpacked_once(fmus, counted, private_tmp):
    comps, links = chain(fmus["Integrator"], [fmus["Gain"]] * 15)
    rows = simulate(comps, links, 0.2, H)
    assert counted == {"parsed": 2, "unpacked": 2}  # Integrator and Gain
    assert list(private_tmp.iterdir()) == []  # every unpacked folder removed
    previous = rows["int.x"]
    for i, k in enumerate(K, start=1):  # each gain its own k, exactly
        assert np.array_equal(rows[f"g{i}.y"], k * previous)
        previous = rows[f"g{i}.y"]


def test_shared_binary_gives_the_rows_of_one_file_per_instance(fmus, tmp_path):
    shared = simulate(*chain(fmus["Integrator"], [fmus["Gain"]] * 15), 0.5, H)
    own = simulate(*chain(fmus["Integrator"], copies(fmus["Gain"], tmp_path / "g", 15)), 0.5, H)
    assert same_rows(shared, own)
    assert shared["int.x"][-1] != shared["int.x"][0]  # it moved


def test_instances_of_one_binary_are_independent(fmus):
    def loop(name, x0, k):
        return ([Component(f"{name}i", fmus["Integrator"], {"x0": x0}),
                 Component(f"{name}g", fmus["Gain"], {"k": k})],
                [Connection(f"{name}i.x", f"{name}g.u"), Connection(f"{name}g.y", f"{name}i.u")])
    (ca, la), (cb, lb) = loop("a", 1.0, -0.5), loop("b", 2.0, -3.0)
    both = simulate(ca + cb, la + lb, 0.5, H)
    alone_a, alone_b = simulate(ca, la, 0.5, H), simulate(cb, lb, 0.5, H)
    for name in ("ai.x", "ag.y"):
        assert np.array_equal(both[name], alone_a[name])
    for name in ("bi.x", "bg.y"):
        assert np.array_equal(both[name], alone_b[name])
    # explicit Euler of x' = k x, by hand
    x = 2.0 * (1 - 3.0 * H) ** np.arange(501)
    assert np.allclose(both["bi.x"], x, rtol=1e-12, atol=0)


def freed_states(monkeypatch):
    """Instance name -> whether it was still instantiated (callable) when freed."""
    states, free = {}, instance_module.FmuInstance.free

    def recording(self):
        states[self.name] = self.instantiated
        return free(self)

    monkeypatch.setattr(instance_module.FmuInstance, "free", recording)
    return states


def test_fatal_of_one_instance_corrupts_its_binary_for_its_siblings(fmus, monkeypatch,
                                                                    private_tmp, tmp_path):
    faulty, fine = {"fail_at": 0.05, "fail_status": 4}, {}
    states = freed_states(monkeypatch)
    comps = [Component("bad", fmus["Faulty"], faulty), Component("ok", fmus["Faulty"], fine)]
    with pytest.raises(CoSimulationError, match="bad: fmi2DoStep .* fmi2Fatal"):
        simulate(comps, [], 0.1, H)
    assert states == {"bad": False, "ok": False}  # neither called again
    assert list(private_tmp.iterdir()) == []
    one, two = copies(fmus["Faulty"], tmp_path / "f", 2)  # two files: two binaries
    with pytest.raises(CoSimulationError, match="fmi2Fatal"):
        simulate([Component("bad", one, faulty), Component("ok", two, fine)], [], 0.1, H)
    assert states == {"bad": False, "ok": True}
    rows = simulate([Component("f", fmus["Faulty"])], [], 0.1, H)  # a fresh copy runs
    assert np.allclose(rows["f.y"], np.arange(101) * H, rtol=0, atol=1e-12)


def once_per_process(fmu: Path, dest: Path) -> Path:
    """A copy of the FMU `fmu` that says canBeInstantiatedOnlyOncePerProcess."""
    with zipfile.ZipFile(fmu) as z, zipfile.ZipFile(dest, "w") as out:
        for info in z.infolist():
            data = z.read(info)
            if info.filename == "modelDescription.xml":
                data = data.replace(b"<CoSimulation ",
                                    b'<CoSimulation canBeInstantiatedOnlyOncePerProcess="true" ')
            out.writestr(info, data)
    return dest


def test_an_fmu_instantiated_once_per_process_gets_a_copy_per_instance(fmus, counted, tmp_path):
    gain = once_per_process(fmus["Gain"], tmp_path / "Once.fmu")
    comps = [Component("int", fmus["Integrator"], {"x0": 1.0}),
             Component("a", gain, {"k": 3.0}), Component("b", gain, {"k": 5.0})]
    links = [Connection("int.x", "a.u"), Connection("int.x", "b.u"), Connection("a.y", "int.u")]
    rows = simulate(comps, links, 0.1, H)
    assert counted == {"parsed": 2, "unpacked": 3}
    assert np.array_equal(rows["b.y"], 5 * rows["int.x"])
    assert np.array_equal(rows["a.y"], 3 * rows["int.x"])


def test_a_file_of_the_same_content_is_not_parsed_again_a_changed_one_is(fmus, counted,
                                                                        tmp_path):
    first, second = copies(fmus["Gain"], tmp_path / "g", 2)
    md = instance_module.read_description(first)
    assert instance_module.read_description(second) is md and counted["parsed"] == 1
    with zipfile.ZipFile(second, "a") as z:
        z.writestr("resources/extra.txt", "changed")
    assert instance_module.read_description(second) is not md and counted["parsed"] == 2
    second.write_bytes(b"not a zip")
    with pytest.raises(CoSimulationError, match="not a zip archive"):
        instance_module.read_description(second)


def test_the_kept_descriptions_are_bounded_and_by_limit(fmus, counted, monkeypatch):
    monkeypatch.setattr(instance_module, "READ_CACHE_SIZE", 1)
    instance_module.read_description(fmus["Gain"])
    instance_module.read_description(fmus["Integrator"])  # Gain's forgotten
    instance_module.read_description(fmus["Gain"])
    assert counted["parsed"] == 3
    size = fmus["Gain"].stat().st_size  # stored uncompressed: about its declared size
    with pytest.raises(CoSimulationError, match="more than the limit of 10 bytes"):
        instance_module.read_description(fmus["Gain"], limit=10)
    assert instance_module.read_description(fmus["Gain"], limit=100 * size) is not None
