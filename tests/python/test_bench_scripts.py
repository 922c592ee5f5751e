"""Every Python benchmark script runs for a few iterations (a smoke test, so none rots; no timing
is asserted), and `bench/write_benchmarks.py --quick` writes a BENCHMARKS-style file whose
figures come from the run."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ENV = dict(os.environ, MPLBACKEND="Agg", OPENBLAS_NUM_THREADS="1")


@pytest.mark.parametrize("script,args", [
    ("compare_care.py", ["--repeat", "1", "--number", "3"]),
    ("compare_dre.py", ["--repeats", "1", "--methods", "LSODA"]),
    ("bench_tpbvp.py", ["--repeat", "1", "--repeat-slow", "1"]),
])
def test_python_benchmark_script_runs(script, args):
    r = subprocess.run([sys.executable, str(ROOT / "bench" / script), *args], capture_output=True,
                       text=True, timeout=300, env=ENV, cwd=ROOT)
    assert r.returncode == 0, f"{script}:\n{r.stdout[-2000:]}\n{r.stderr[-2000:]}"
    assert re.search(r"\d", r.stdout), f"{script} printed no figures"


def test_write_benchmarks_quick_smoke(tmp_path):
    build = ROOT / "build" / "cpp"
    if not (build / "bench" / "vpflip_bench").is_file() or not (build / "bench" / "vpflip_latency").is_file():
        pytest.skip("the C++ benchmarks are not built (make test builds them before the Python tests)")
    out = Path("build") / "test-benchmarks" / "BENCHMARKS.md"
    (ROOT / out).unlink(missing_ok=True)
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "write_benchmarks.py"), "--quick", "--no-build",
                        "--build-dir", "build/cpp", "--out", str(out)], capture_output=True, text=True,
                       timeout=600, env=ENV, cwd=ROOT)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    text = (ROOT / out).read_text()
    assert "Quick smoke run" in text and "## Machine" in text
    for figure in ("p50 of 2000 steps", "heap allocations inside the step calls", "BM_GeometricControlStep",
                   "BM_DreSweepsBoth", "vpflip.solve_flip_trajectory", "machine floor", "paced at 1 kHz",
                   "control_step / ratio_peer_over_vpflip_median"):
        assert figure in text, figure
    assert str(ROOT) not in text and str(Path.home()) not in text  # no path of the machine
