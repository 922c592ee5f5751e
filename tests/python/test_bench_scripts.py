"""Every Python benchmark script runs for a few iterations (a smoke test, so none rots; no timing
is asserted), and `bench/write_benchmarks.py --quick` writes a BENCHMARKS-style file whose
figures come from the run."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")
#: The benchmark scripts' smoke runs belong to `make bench-smoke` (CI runs it after make test),
#: which builds the C++ benchmarks first; `make test` deselects them.
pytestmark = pytest.mark.bench
BENCH_BUILD = os.environ.get("VPFLIP_BENCH_BUILD", "build/bench")


@pytest.mark.parametrize("script,args", [
    ("compare_care.py", ["--repeat", "1", "--number", "3"]),
    ("compare_dre.py", ["--repeats", "1", "--methods", "LSODA"]),
    ("bench_tpbvp.py", ["--repeat", "1", "--repeat-slow", "1"]),
    ("campaign_throughput.py", ["--flips", "4", "--repeats", "1", "--runs", "1", "--workers", "1"]),
])
def test_python_benchmark_script_runs(script, args):
    r = subprocess.run([sys.executable, str(ROOT / "bench" / script), *args], capture_output=True,
                       text=True, timeout=300, env=ENV, cwd=ROOT)
    assert r.returncode == 0, f"{script}:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    assert re.search(r"\d", r.stdout), f"{script} printed no figures"


def test_write_benchmarks_quick_smoke(tmp_path):
    build = ROOT / BENCH_BUILD
    for exe in ("vpflip_bench", "vpflip_latency"):
        assert (build / "bench" / exe).is_file(), f"{BENCH_BUILD}/bench/{exe} is not built: run make bench-smoke"
    out = Path("build") / "test-benchmarks" / "BENCHMARKS.md"
    (ROOT / out).unlink(missing_ok=True)
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "write_benchmarks.py"), "--quick", "--no-build",
                        "--build-dir", BENCH_BUILD, "--out", str(out)], capture_output=True, text=True,
                       timeout=600, env=ENV, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    text = (ROOT / out).read_text()
    assert "Quick smoke run" in text and "## Machine" in text
    for figure in ("p50 of 2000 steps", "heap allocations inside the step calls", "BM_GeometricControlStep",
                   "BM_DreSweepsBoth", "vpflip.solve_flip_trajectory", "machine floor", "paced at 1 kHz",
                   "control_step / ratio_peer_over_vpflip_median",
                   "through run_campaign on the default LocalCluster", "Dask's overhead"):
        assert figure in text, figure
    assert str(ROOT) not in text and str(Path.home()) not in text  # no path of the machine


def test_all_effects_benchmark_times_the_all_effects_study_run():
    """BM_RegulationRun6sAllEffects builds its configuration by hand in C++; its counter (the
    run's final position error) equals vpflip.simulate() of regulation-geometric with
    vpflip.effects_study.ALL_EFFECTS, so the 2x target is measured on the run the study reports."""
    import json

    import vpflip
    from vpflip.effects_study import ALL_EFFECTS

    exe = ROOT / BENCH_BUILD / "bench" / "vpflip_bench"
    assert exe.is_file(), f"{BENCH_BUILD}/bench/vpflip_bench is not built: run make bench-smoke"
    r = subprocess.run([str(exe), "--benchmark_filter=BM_RegulationRun6sAllEffects$", "--benchmark_min_time=0.001",
                        "--benchmark_format=json"], capture_output=True, text=True, timeout=300, env=ENV, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-2000:]
    (bench,) = json.loads(r.stdout)["benchmarks"]
    assert not bench.get("error_occurred"), bench.get("error_message")
    result = vpflip.simulate(vpflip.load_scenario("regulation-geometric").with_overrides(**ALL_EFFECTS))
    expected = result.metrics["final_position_error_m"]
    assert expected > 0.1  # the wind and the mismatch leave an offset: not the ideal run
    assert bench["final_position_error_m"] == pytest.approx(expected, rel=1e-9)


def _bench_module(name: str):
    """A module of bench/ by file name (bench/ is not a package)."""
    spec = importlib.util.spec_from_file_location(name, ROOT / "bench" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    return mod


def test_compare_revisions_arguments_parse():
    """bench/compare_revisions.py's options only: a real run builds two revisions (minutes), so
    the suite never starts one."""
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "compare_revisions.py"), "--help"],
                       capture_output=True, text=True, timeout=60, env=ENV, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    for option in ("--base", "--repeats", "--json", "--quick", "--jobs"):
        assert option in r.stdout, option
    cr = _bench_module("compare_revisions")
    args = cr.parse_args(["--base", "abc1234", "--repeats", "3", "--json", "x.json", "--jobs", "1"])
    assert (args.base, args.repeats, str(args.json), args.jobs, args.quick) == ("abc1234", 3, "x.json", 1, False)
    defaults = cr.parse_args([])
    assert (defaults.base, defaults.repeats) == ("5d963e6", 9)
    assert cr.parse_args(["--quick"]).repeats == 2
    bad = subprocess.run([sys.executable, str(ROOT / "bench" / "compare_revisions.py"), "--repeats", "0"],
                         capture_output=True, text=True, timeout=60, env=ENV, cwd=ROOT)
    assert bad.returncode == 2 and "--repeats must be >= 1, got 0" in bad.stderr


def test_revisions_section_marks_worse_figures():
    """BENCHMARKS.md's before/after section from a made-up comparison: the command, the base
    commit, a figure more than 5 % worse marked, a head-only figure beside its partner."""
    fig = {"unit": "ms", "repeats": {"base": 5, "head": 5}, "benchmark": None}
    res = {"command": "python bench/compare_revisions.py --repeats 5", "date": "2026-01-01 00:00 UTC",
           "base": {"rev": "5d963e6", "sha": "5d963e6" + "0" * 33, "describe": "5d963e6"},
           "head": {"sha": "1" * 40, "describe": "1111111-dirty"},
           "config": {"repeats": 5, "limit_ratio": 1.05, "simulate_calls_per_process": 11},
           "machine": {"cpu_model": "a CPU", "logical_cpus": 2, "cores_per_package": 1,
                       "load_average_start": [1.0, 1.0, 1.0], "load_average_end": [2.0, 2.0, 2.0]},
           "figures": [
               {**fig, "key": "a", "label": "the fine one", "base_median": 10.0, "head_median": 10.4,
                "ratio_head_over_base": 1.04, "worse_than_limit": False, "ratio_paired_median": 1.03,
                "ratio_paired_range": [1.01, 1.06]},
               {**fig, "key": "b", "label": "the slow one", "base_median": 10.0, "head_median": 11.0,
                "ratio_head_over_base": 1.10, "worse_than_limit": True},
               {**fig, "key": "c", "label": "head only", "base_median": None, "head_median": 9.0,
                "ratio_head_over_base": None, "worse_than_limit": False, "next_to": "a",
                "ratio_head_over_next_to": 0.865}]}
    text = "\n".join(_bench_module("revisions_section").render(res))
    assert "## Before and after the closed-loop redesign" in text
    assert "`python bench/compare_revisions.py --repeats 5`" in text and "`5d963e6`" in text
    assert "| the slow one | 10 ms | 11 ms | 1.100 |  | **worse** |" in text
    assert "| the fine one | 10 ms | 10.4 ms | 1.040 | 1.030 (1.01 to 1.06) | yes |" in text
    assert "0.865x the row \"the fine one\"" in text
    assert "1 of 2 figures within 5 %; worse: the slow one." in text
