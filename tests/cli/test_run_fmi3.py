"""`mgsta-cosim run --fmi 3` (issue 25): the paper scenario on the native
FMUs' FMI 3.0 builds gives the FMI 2.0 run's CSV byte for byte (the same C
maths behind another FMI glue); the record says which FMUs ran; a pythonfmu
FMU with --fmi 3 and a bad version are one line, exit 2, before anything is
built; run files and campaign specs take `fmi` too."""
import json

import pytest

from mgsta_cosim.campaign import campaign, load_spec
from mgsta_cosim.cli import main

FMI3 = {"robot": "OmniRobotFMI3.fmu", "controller": "MGSTAControllerFMI3.fmu",
        "reference": "ReferenceFMI3.fmu"}


def _run(models, out, capsys, *extra, stop="10"):
    code = main(["run", "--models", str(models), "--stop-time", stop, "--out", str(out),
                 "--format", "png", *extra])
    printed = capsys.readouterr()
    assert code == 0, printed.err
    return printed.out


@pytest.mark.slow
def test_the_paper_run_on_fmi3_fmus_is_the_fmi2_run_byte_for_byte(models, tmp_path, capsys):
    printed3 = _run(models, tmp_path / "fmi3", capsys, "--fmi", "3")
    _run(models, tmp_path / "fmi2", capsys, "--fmi", "2", "--fmus", "native")
    for instance, file in FMI3.items():
        assert f"{instance}: native-fmi3 ({file})" in printed3
    csv3 = (tmp_path / "fmi3" / "paper.csv").read_bytes()
    assert csv3 == (tmp_path / "fmi2" / "paper.csv").read_bytes()
    assert csv3.count(b"\n") == 10002   # the header and t = 0, 1 ms, ..., 10 s
    record = json.loads((tmp_path / "fmi3" / "paper.json").read_text())
    assert record["fmi"] == 3
    assert {k: v["file"] for k, v in record["fmus"].items()} == FMI3
    assert {v["implementation"] for v in record["fmus"].values()} == {"native-fmi3"}


@pytest.mark.parametrize("options,words", [
    (["--fmi", "3", "--fmus", "python"], "reference"),
    (["--fmi", "3", "--controller", "python"], "controller"),
    (["--fmi", "3", "--plant", "python"], "robot"),
])
def test_a_pythonfmu_fmu_with_fmi3_is_one_line_before_anything_is_built(
        tmp_path, capsys, options, words):
    empty = tmp_path / "models"
    code = main(["run", "--models", str(empty), "--out", str(tmp_path / "out"), *options])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1, err
    assert "FMI 3.0" in err and words in err and "Traceback" not in err
    assert not empty.exists()   # nothing built


def test_an_unknown_fmi_version_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["run", "--fmi", "4", "--out", str(tmp_path)])
    assert exc.value.code == 2
    assert "invalid choice: 4" in capsys.readouterr().err


@pytest.mark.parametrize("text,problem", [
    ('fmi = 4\n', "fmi: unknown FMI version 4 (choose from 2, 3)"),
    ('fmi = "3"\n', "fmi: unknown FMI version '3' (choose from 2, 3)"),
    ('fmi = 3\ncontroller = "python"\n',
     "fmi: 3 is for the native FMUs' FMI 3.0 builds, not with controller = python"),
])
def test_a_run_file_s_fmi_is_checked(tmp_path, capsys, text, problem):
    config = tmp_path / "run.toml"
    config.write_text(text)
    code = main(["run", "--config", str(config), "--models", str(tmp_path / "m"),
                 "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and problem in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.slow
def test_a_campaign_on_fmi3_fmus_gives_the_fmi2_campaign_s_rows(models, tmp_path):
    spec = tmp_path / "spec.toml"
    body = ('stop_time = 2.0\nruns = 6\nseed = 3\n[parameters]\n'
            '"robot.m1" = {uniform = [2.0, 4.0]}\n"robot.q0[1]" = {uniform = [-0.2, 0.2]}\n')
    spec.write_text(body)
    rows2 = campaign(load_spec(spec), workers=1, models=models)
    spec.write_text("fmi = 3\n" + body)
    rows3 = campaign(load_spec(spec), workers=1, models=models)
    assert len(rows3) == 6
    assert [str(r) for r in rows3] == [str(r) for r in rows2]
