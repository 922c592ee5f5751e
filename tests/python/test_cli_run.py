"""`vpflip run`, `vpflip scenarios` and `vpflip show`, driven end to end in a temporary folder."""

from __future__ import annotations

import json

import pytest

from vpflip.cli import main


def test_scenarios_lists_every_builtin_with_its_description(capsys):
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    for name in ("regulation-geometric", "regulation-gpgv", "tracking"):
        assert name in out
    assert "GPGV" in out


def test_show_edit_run_round_trip(tmp_path, capsys):
    assert main(["show", "regulation-gpgv"]) == 0
    text = capsys.readouterr().out
    assert "[simulation]" in text and "dt = 0.001" in text
    mine = tmp_path / "mine.toml"
    mine.write_text(text.replace("t_final = 6.0", "t_final = 2.5").replace('name = "regulation-gpgv"',
                                                                          'name = "mine"'))
    assert main(["run", str(mine), "--out", str(tmp_path / "out"), "--no-figures"]) == 0
    m = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert m["steps"] == 2500 and m["scenario"]["scenario"]["name"] == "mine"


def test_run_with_set_overrides_and_no_silent_overwrite(tmp_path, capsys):
    out = tmp_path / "geo"
    args = ["run", "regulation-geometric", "--set", "simulation.t_final=2.5", "--set",
            "allocation.mode=converged", "--out", str(out), "--no-figures"]
    assert main(args) == 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["dt_s"] == 0.001 and m["steps"] == 2500
    assert m["readings"]["allocation_mode"] == "converged"
    assert main(args) == 2
    assert "not empty" in capsys.readouterr().err
    assert main(args + ["--force"]) == 0


@pytest.mark.parametrize(
    "argv,message",
    [
        (["run", "regulation-geometric", "--set", "simulation.dtt=1"], "did you mean 'dt'"),
        (["run", "regulation-geometric", "--set", "simulation.dt=-1"], "simulation.dt = -1"),
        (["run", "regulation-geometric", "--set", "dt=1"], "expected table.key=value"),
        (["run", "no-such-scenario"], "no built-in scenario named"),
        (["show", "regulation-gpvg"], "did you mean 'regulation-gpgv'"),
        (["run", "regulation-geometric", "--set", "vehicle.mass=100"],
         "the vehicle cannot hover: mass = 100 kg weighs m g = 981 N, more than the rotors' maximum thrust"),
        (["run", "regulation-gpgv", "--set", "mismatch.mass=30"], "the plant (vehicle x mismatch) cannot hover"),
        (["run", "regulation-gpgv", "--set", "actuator.time_constant=2e-4"],
         "actuator.time_constant [s] = 0.0002 is too short for the plant's RK4 step dt = 0.001 s"),
    ],
)
def test_bad_input_exits_2_with_a_message(tmp_path, capsys, argv, message):
    assert main(argv + (["--out", str(tmp_path / "x")] if argv[0] == "run" else [])) == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    "toml,message",
    [
        ("[simulaton]\ndt = 1e-3\n", "unknown table [simulaton]; did you mean 'simulation'?"),
        ("[simulation]\ndt = \"fast\"\n", "simulation.dt = 'fast': must be a number"),
        ("[simulation]\nplant = \"rigid\"\n", "must be one of paper_eq7, rigid_body, euler"),
        ("[weights]\nQ_o = [1, 1, 1]\n", "weights.Q_o = [1, 1, 1]: must have 6 entries, got 3"),
        ("[flip]\nt2 = 7.0\n", "flip.t2 = 7.0 must be <= simulation.t_final = 6.0"),
        ("[simulation]\ndt = 1e-9\n", "simulation.t_final / simulation.dt = 6.0 / 1e-09 = 6e+09 steps must be <= 1e7"),
        ("[simulation\ndt = 1e-3\n", "not valid TOML"),
    ],
)
def test_every_validation_error_class_in_a_file_exits_2_before_anything_runs(tmp_path, capsys, toml, message):
    f = tmp_path / "bad.toml"
    f.write_text(toml)
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


# weights.Q_o = [1e12, ...] failed here at step 1894 before; it is refused before the run now,
# since its attitude loop at hover is unstable when sampled every 1 ms (test_hover_loop.py).
@pytest.mark.parametrize("override,step", [("simulation.dt=0.05", "step 1 ")])
def test_a_step_too_long_for_the_closed_loop_is_named_as_such(tmp_path, capsys, override, step):
    # It leaves SO(3) inside the RK4 step; the failure names the step size, not a bad R.
    assert main(["run", "regulation-geometric", "--set", override, "--no-figures",
                 "--out", str(tmp_path / "run")]) == 1
    err = capsys.readouterr().err
    assert f"the plant's attitude left SO(3) at {step}" in err, err
    assert "the step is too long for the closed loop's fastest motion" in err
