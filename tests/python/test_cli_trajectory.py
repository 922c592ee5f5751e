"""`vpflip trajectory`: files written, exit codes, messages."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

import vpflip
from vpflip import cli
from vpflip.plotting import TRAJECTORY_FIGURES


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("vpflip-cli-cache")


@pytest.fixture(scope="module")
def paper_run(cache_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[int, Path]:
    out = tmp_path_factory.mktemp("run") / "paper"
    # "--end -3,2,1" also checks that a value starting with '-' is taken as a value
    code = cli.main(["trajectory", "--end", "-3,2,1", "--out", str(out), "--cache-dir", str(cache_dir)])
    return code, out


def test_trajectory_writes_csv_summary_and_figures(paper_run):
    code, out = paper_run
    assert code == 0
    with (out / "trajectory.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0][:13] == ["t", *vpflip.STATE_NAMES]
    assert len(rows) == 1 + 301
    last = dict(zip(rows[0], map(float, rows[-1])))
    assert (last["x"], last["y"], last["z"]) == pytest.approx((-3.0, 2.0, 1.0), abs=1e-9)
    assert last["phi"] == pytest.approx(math.pi, abs=1e-9)
    summary = json.loads((out / "trajectory.json").read_text())
    assert summary["solver"]["success"] is True
    assert summary["problem"]["readings"]["tpbvp_control_weight"] == "identity_6"
    for name in TRAJECTORY_FIGURES:
        png = out / "figures" / f"{name}.png"
        assert png.stat().st_size > 5000
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_bad_final_time_exits_2_naming_the_value(tmp_path, capsys, cache_dir):
    out = tmp_path / "o"
    assert cli.main(["trajectory", "--tf", "-1", "--out", str(out), "--cache-dir", str(cache_dir)]) == 2
    err = capsys.readouterr().err
    assert "tf" in err and "-1" in err
    assert not out.exists()


def test_nan_endpoint_exits_2_naming_the_value(tmp_path, capsys, cache_dir):
    assert cli.main(["trajectory", "--start", "0,nan,0", "--out", str(tmp_path / "o"),
                     "--cache-dir", str(cache_dir)]) == 2
    assert "start_position[1]" in capsys.readouterr().err


def test_unparsable_number_exits_2(tmp_path, capsys):
    assert cli.main(["trajectory", "--flip", "half", "--out", str(tmp_path / "o")]) == 2
    assert "half" in capsys.readouterr().err


def test_pitch_flip_exits_2_with_the_reason(tmp_path, capsys, cache_dir):
    assert cli.main(["trajectory", "--axis", "pitch", "--out", str(tmp_path / "o"),
                     "--cache-dir", str(cache_dir)]) == 2
    assert "singular" in capsys.readouterr().err


def test_solver_failure_exits_1(tmp_path, capsys, cache_dir):
    assert cli.main(["trajectory", "--max-nodes", "30", "--no-continuation", "--no-figures",
                     "--out", str(tmp_path / "o"), "--cache-dir", str(cache_dir)]) == 1
    assert "max relative residual" in capsys.readouterr().err


def test_refuses_a_non_empty_folder_unless_forced(tmp_path, capsys, cache_dir):
    out = tmp_path / "o"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    args = ["trajectory", "--tf", "2.5", "--flip", "pi/2", "--no-figures", "--out", str(out),
            "--cache-dir", str(cache_dir)]
    assert cli.main(args) == 2
    assert "--force" in capsys.readouterr().err
    assert not (out / "trajectory.csv").exists()
    assert cli.main(args + ["--force"]) == 0
    assert (out / "trajectory.csv").exists() and (out / "keep.txt").read_text() == "mine"
    summary = json.loads((out / "trajectory.json").read_text())
    assert summary["problem"]["final_euler_rad"][0] == pytest.approx(math.pi / 2)


def test_help_exits_0_and_lists_the_subcommand(capsys):
    assert cli.main(["--help"]) == 0
    assert "trajectory" in capsys.readouterr().out
    assert cli.main(["trajectory", "--help"]) == 0


def test_module_runs_as_a_program():
    done = subprocess.run([sys.executable, "-m", "vpflip.cli", "trajectory", "--help"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "--flip" in done.stdout


@pytest.mark.parametrize("text, value", [("3", 3.0), ("-pi/2", -math.pi / 2), ("2*pi", 2 * math.pi),
                                         ("1e-6", 1e-6)])
def test_numbers_accept_pi_expressions(text, value):
    assert cli.parse_number(text) == pytest.approx(value)
