"""`vpflip reproduce` end to end in a temporary folder: the report, its table next to the paper,
the readings, the figures, the timings; and what every subcommand shares (--help with an
example, --quiet, exit codes, no overwrite, no half-written file after an interrupt)."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from vpflip import report
from vpflip.cli import SUBCOMMANDS, build_parser, main

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "paper"
    rc = main(["reproduce", "--out", str(out), "--quiet", "--animate"])  # what `make demo` runs
    return rc, out


def _metrics(out: Path) -> dict[str, dict]:
    return {n: json.loads((out / n / "metrics.json").read_text()) for n in report.PAPER_RUNS}


def test_reproduce_writes_each_run_and_both_reports(reproduced):
    rc, out = reproduced
    assert rc == 0
    for name in report.PAPER_RUNS:
        assert (out / name / "metrics.json").is_file()
        assert (out / name / "trajectory.csv").is_file()
        assert sorted((out / name / "figures").glob("fig*.png"))
    for f in ("report.md", "report.html", "summary.json", "animation_regulation.gif", "animation_tracking.gif"):
        assert (out / f).stat().st_size > 0
    assert "## Animation" in (out / "report.md").read_text()
    assert not list(out.rglob("*.tmp")), "a temporary file was left behind"


def test_report_table_puts_the_runs_numbers_next_to_the_papers(reproduced):
    _, out = reproduced
    md = (out / "report.md").read_text()
    ms = _metrics(out)
    for paper in ("45 mm", "14.4 mm", "4.4 mm", "about 2.3 s", "-pi (flipped the other way)"):
        assert f"| {paper} |" in md
    # the numbers in the table are the runs' own metrics, not typed
    rows = {(r[0], r[1]): r for r in report.comparison_rows(ms)}
    err = ms["tracking"]["tracking_error_final_m"] * 1e3
    assert rows[("tracking", "final tracking error")][3] == f"{err:.4g} mm"
    assert f"| {err:.4g} mm |" in md
    roll = ms["regulation-geometric"]["final_euler_rad"][0]
    assert f"| {roll:.4g} rad |" in md
    geo_mm = ms["regulation-geometric"]["final_position_error_m"] * 1e3
    assert rows[("geometric", "final position error")][4] == f"{geo_mm / 14.4:.2f} x the paper's"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ok"] is True and len(summary["comparison"]) == len(report.PAPER_REPORTED)


def test_report_lists_every_reading_each_run_used_with_its_reason(reproduced):
    _, out = reproduced
    md = (out / "report.md").read_text()
    section = md.split("## Readings used", 1)[1].split("\n## ", 1)[0]
    doc = report.readings_doc((ROOT / "docs" / "readings.md").read_text())
    for name, m in _metrics(out).items():
        for reading in m["readings"]:
            assert f"| {reading} |" in section, f"{name}: reading {reading} missing from the report"
            assert report.reading_doc_row(reading, doc) is not None, \
                f"{name} records reading {reading!r}, which docs/readings.md does not document"
    assert "not in docs/readings.md" not in section


def test_report_shows_figures_3_to_19_in_the_papers_order(reproduced):
    _, out = reproduced
    md = (out / "report.md").read_text()
    numbers = [int(n) for n in re.findall(r"^### Fig\. (\d+)\.", md, flags=re.M)]
    assert numbers == list(range(3, 20))
    for rel in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md):
        assert (out / rel).is_file(), rel
    # Figs. 14 and 17 show (a) geometric and (b) GPGV side by side
    fig17 = md.split("### Fig. 17.", 1)[1].split("###", 1)[0]
    assert "regulation-geometric/figures/fig17_blades.png" in fig17
    assert "regulation-gpgv/figures/fig17_blades.png" in fig17


def test_report_html_is_self_contained(reproduced):
    _, out = reproduced
    html = (out / "report.html").read_text()
    srcs = re.findall(r'src="([^"]*)"', html)
    assert len(srcs) >= 17 + 2  # Figs. 3-19, two of them side by side
    assert all(s.startswith("data:image/png;base64,") or s.startswith("data:image/gif;base64,") for s in srcs)
    assert sum(s.startswith("data:image/gif;base64,") for s in srcs) == 2  # the two animations
    assert "<table>" in html and "14.4 mm" in html


def test_report_gives_the_timing_of_each_stage(reproduced):
    _, out = reproduced
    md = (out / "report.md").read_text()
    section = md.split("## Timings of each stage", 1)[1].split("\n## ", 1)[0]
    for stage in ("TPBVP solve", "backward sweeps", "closed loop (C++)", "files and figures",
                  "comparison figures"):
        assert stage in section
    timings = json.loads((out / "summary.json").read_text())["timings_s"]
    assert all(v > 0 and math.isfinite(v) for tm in timings.values() for v in tm.values())


def test_reproduce_refuses_a_non_empty_folder_without_force(reproduced, capsys):
    _, out = reproduced
    before = (out / "report.md").stat().st_mtime_ns
    assert main(["reproduce", "--out", str(out), "--no-figures"]) == 2
    assert "not empty" in capsys.readouterr().err
    assert (out / "report.md").stat().st_mtime_ns == before


def test_reproduce_with_overrides_says_the_settings_are_not_the_papers(tmp_path, capsys):
    out = tmp_path / "coarse"
    assert main(["reproduce", "--out", str(out), "--no-figures", "--set", "simulation.dt=2e-3"]) == 0
    stdout = capsys.readouterr().out
    assert "report:" in stdout and "45 mm" in stdout
    md = (out / "report.md").read_text()
    assert "not the paper's settings" in md and "simulation.dt = 0.002" in md
    assert json.loads((out / "tracking" / "metrics.json").read_text())["dt_s"] == 0.002
    assert "## Figures" not in md


def test_every_subcommand_has_help_with_an_example(capsys):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    assert set(sub.choices) == set(SUBCOMMANDS) >= {"reproduce", "run", "scenarios", "show",
                                                   "trajectory", "bench"}
    for name in SUBCOMMANDS:
        assert main([name, "--help"]) == 0
        text = capsys.readouterr().out
        assert "examples:" in text and f"vpflip {name}" in text.split("examples:", 1)[1], name
        assert "--quiet" in text


def test_quiet_prints_nothing_on_success(tmp_path, capsys):
    assert main(["run", "regulation-gpgv", "--set", "simulation.t_final=2.5", "--no-figures",
                 "--out", str(tmp_path / "q"), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""
    assert main(["run", "regulation-gpgv", "--set", "simulation.t_final=2.5", "--no-figures",
                 "--out", str(tmp_path / "l")]) == 0
    assert "final position error" in capsys.readouterr().out


def test_failed_run_exits_1_naming_the_step_and_the_reason(tmp_path, capsys):
    out = tmp_path / "coarse"
    # dt = 0.05 s passes the hover-loop check (0.098 s) and leaves SO(3) at step 1.
    assert main(["run", "regulation-geometric", "--set", "simulation.dt=0.05", "--no-figures",
                 "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert re.search(r"at step \d+ \(t = [0-9.]+ s\)", err), err
    m = json.loads((out / "metrics.json").read_text())
    assert m["ok"] is False and "step" in m["failure"]


@pytest.mark.parametrize("argv,message", [
    (["reproduce", "--set", "simulation.dtt=1"], "did you mean 'dt'"),
    (["reproduce", "--set", "flip.value=true"], "flip.value = True"),
    (["reproduce", "--set", "vehicle.mass=0"], "vehicle.mass = 0"),
    (["bench", "--steps", "3"], "--steps must be >= 100, got 3"),
])
def test_bad_input_to_reproduce_and_bench_exits_2(tmp_path, capsys, argv, message):
    out = tmp_path / "never"
    assert main(argv + (["--out", str(out)] if argv[0] == "reproduce" else [])) == 2
    assert message in capsys.readouterr().err
    assert not out.exists() or not any(out.iterdir())
    assert not out.exists()  # validation comes before the folder is made


_INTERRUPT = textwrap.dedent("""
    import os, signal, sys
    import vpflip._io as io
    real_fsync = os.fsync
    target = sys.argv[1]

    def fsync_then_interrupt(fd):
        # a real Ctrl-C (SIGINT) arriving while {target} is half written
        if os.readlink(f"/proc/self/fd/{fd}").split("/")[-1].startswith("." + target):
            os.kill(os.getpid(), signal.SIGINT)
        real_fsync(fd)

    io.os.fsync = fsync_then_interrupt
    from vpflip.cli import main
    sys.exit(main(sys.argv[2:]))
""")


@pytest.mark.parametrize("command,target", [
    (["run", "regulation-gpgv", "--no-figures"], "trajectory.csv"),
    (["run", "regulation-gpgv", "--no-figures"], "metrics.json"),
    (["trajectory", "--no-figures"], "trajectory.csv"),
    (["trajectory", "--no-figures"], "trajectory.json"),
])
def test_an_interrupted_run_leaves_no_half_written_file(tmp_path, command, target):
    out = tmp_path / "run"
    script = tmp_path / "interrupt.py"
    script.write_text(_INTERRUPT.replace("{target}", target))
    r = subprocess.run([sys.executable, str(script), target, *command, "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 130, r.stderr
    assert "interrupted" in r.stderr
    left = sorted(p.name for p in out.iterdir())
    assert target not in left and not [n for n in left if n.endswith(".tmp")], left
    if command[0] == "run":
        assert "metrics.json" not in left  # written last: no metrics without the data


def test_an_output_folder_that_cannot_be_made_exits_2(tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    assert main(["run", "regulation-gpgv", "--no-figures", "--out", str(blocker / "sub")]) == 2
    assert "error:" in capsys.readouterr().err


def test_docs_scenarios_md_is_generated_from_the_schema():
    from vpflip.scenario import SCHEMA, schema_markdown

    text = (ROOT / "docs" / "scenarios.md").read_text()
    assert text == schema_markdown(), "docs/scenarios.md is stale: run `make docs`"
    for table, keys in SCHEMA.items():
        assert f"## [{table}]" in text
        for key in keys:
            assert f"| `{key}` |" in text


def test_written_files_get_the_usual_permissions(reproduced):
    import os
    import stat

    _, out = reproduced
    umask = os.umask(0o022)
    os.umask(umask)
    for f in (out / "report.html", out / "tracking" / "metrics.json", out / "tracking" / "trajectory.csv"):
        assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~umask, f


def test_bench_prints_the_latency_table_and_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--steps", "500", "--repeats", "1", "--json", str(out)]) == 0
    text = capsys.readouterr().out
    for name in ("geometric control step", "GPGV control step", "both backward sweeps",
                 "6 s regulation run, C++ loop", "6 s regulation run, simulate()"):
        assert name in text
    rows = json.loads(out.read_text())
    step = next(r for r in rows if r["name"] == "geometric control step")
    assert 0 < step["median"] <= step["p99"] <= step["p999"] <= step["max"]
    assert main(["bench", "--steps", "500", "--repeats", "1", "--json", str(out)]) == 2  # no overwrite


def test_run_animate_puts_the_other_regulation_controller_beside_it(tmp_path):
    from PIL import Image

    out = tmp_path / "anim"
    assert main(["run", "regulation-gpgv", "--set", "simulation.t_final=2.0", "--no-figures",
                 "--animate", "--quiet", "--out", str(out)]) == 0
    with Image.open(out / "animation.gif") as two:
        width_two = two.size[0]
    single = tmp_path / "single"
    assert main(["run", "tracking", "--set", "simulation.t_final=1.0", "--no-figures", "--animate",
                 "--quiet", "--out", str(single)]) == 0
    with Image.open(single / "animation.gif") as one:
        assert width_two > 1.5 * one.size[0]  # two 3D panels side by side, against one
