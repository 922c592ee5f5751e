#!/usr/bin/env python3
"""Regenerate BENCHMARKS.md: every benchmark figure of vpflip, measured by this one command.

    make benchmarks
    (= OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/write_benchmarks.py, after `make install`)

What it runs, in order (all from the repository root, nothing typed by hand):
  1. builds the C++ benchmarks in Release (the `make bench` build folder, build/bench);
  2. ``vpflip_bench --benchmark_format=json``: the Google Benchmark suite, with the repetitions
     each benchmark defines (Repetitions(...) in bench/bench_*.cpp) and 5 for the others, medians
     of the repetitions reported;
  3. ``vpflip_latency --json`` for the geometric and the GPGV controller (10^5 closed-loop steps
     each): p50/p99/p99.9/max of the control step and the heap allocations inside it;
  4. the TPBVP of section 4 (vpflip.solve_flip_trajectory, derivation cached): median of 7 solves;
  5. ``python bench/compare.py --json``: vpflip next to its NumPy/SciPy peer. Whatever figures it
     writes are read generically (every leaf of its "timings" and "agreement"); when the script is
     missing or fails, BENCHMARKS.md says so and the rest is still written;
  5b. ``python bench/campaign_throughput.py --json``: 6 s flips per second through the default
     LocalCluster, the same chunks in a process pool (Dask's overhead) and where a flip's time goes
     (issue 13); skipped, and said so, without the campaign extra (dask, pyarrow, pandas);
  6. with --compare-revisions BASE: ``python bench/compare_revisions.py --base BASE --json
     build/benchmarks/revisions.json`` (the same figures at BASE and at the working tree, side by
     side; two builds of their own, several minutes each); without it, a revisions.json already
     there (from `make bench-compare`) is read as it is (--no-revisions: neither);
then writes BENCHMARKS.md: one table of every figure with the targets, the agreement table, the
machine (CPU model, cores, OS, compiler, Eigen/SUNDIALS/Google Benchmark versions, date), the
section "Before and after the closed-loop redesign" when there is a comparison (rendered by
bench/revisions_section.py) and the command. No filesystem path is ever written into it (checked
before writing). The raw outputs are kept in build/benchmarks/ for inspection.

--quick: a smoke run (tiny repetitions, 2000 latency steps, compare.py --quick); the file then
says in its first lines that its figures are not representative.
Timings depend on the machine and its load; nothing here asserts them (the table marks targets).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy (DESIGN.md); inherited below

import argparse  # noqa: E402
import datetime as _dt  # noqa: E402
import glob  # noqa: E402
import importlib.util  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import re  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Iterable  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
COMMAND = "make benchmarks"

# Targets (DESIGN.md / issue 7): (comparison, limit in SI units or a count).
LATENCY_TARGETS = {("geometric", "p50_us"): ("<=", 5e-6), ("geometric", "p999_us"): ("<=", 20e-6),
                   ("geometric", "allocations"): ("==", 0), ("gpgv", "allocations"): ("==", 0)}
BENCH_TARGETS = {"BM_GeometricControlStep": ("<=", 5e-6),
                 "BM_So3SdreControlStep": ("<=", 3e-6),  # issue 14
                 "BM_RegulationRun6s/gpgv:0": ("<=", 50e-3),
                 "BM_RegulationRun6s/gpgv:1": ("<=", 50e-3),
                 "BM_DreSweepsBoth": ("<=", 10e-3)}
TPBVP_TARGET = ("<=", 0.3)
#: Issue 13: the metrics-only 6 s run, the LocalCluster's flips per second, Dask's overhead.
BENCH_TARGETS["BM_RegulationRun6sMetricsOnly"] = ("<=", 10e-3)
CAMPAIGN_TARGETS = {"campaign_flips_per_s": (">=", 100.0), "dask_overhead_pct": ("<=", 10.0)}
#: Targets on bench/compare.py's figures, by their key path in its JSON "timings" (issue 7),
#: each with the plain name the targets table gives it.
PEER_TARGETS = {
    ("control_step", "ratio_peer_over_vpflip_median"): ((">=", 100), "geometric control step: peer / vpflip (medians)"),
    ("run", "ratio_peer_over_vpflip_simulate"): ((">=", 100), "6 s run: peer / vpflip.simulate()"),
    ("run", "ratio_peer_over_vpflip_cpp_loop"): ((">=", 100), "6 s run: peer / the C++ loop"),
    ("sweep", "translation", "ratio_peer_best_over_vpflip"):
        ((">=", 30), "translation sweep: peer's best solve_ivp / CVODES"),
    ("sweep", "attitude", "ratio_peer_best_over_vpflip"):
        ((">=", 30), "attitude sweep: peer's best solve_ivp / CVODES"),
    ("sweep_both", "ratio_peer_best_over_vpflip"): ((">=", 30), "both sweeps together: peer's best / CVODES"),
    ("tpbvp", "ratio_peer_over_vpflip"): ((">=", 3), "TPBVP: plain solve_bvp (FD Jacobian) / vpflip's cached solve"),
    ("simulate_overhead", "ratio_simulate_over_cpp_loop"):
        (("<=", 1.10), "simulate() from Python / the same run's C++ loop"),
}
BENCH_LABELS = {
    "BM_GeometricControlStep": "geometric control step + allocation (a flip-like path of 1000 states)",
    "BM_GpgvControlStep": "GPGV control step + allocation (the same path)",
    "BM_So3SdreControlStep": "SO(3) SDRE control step + allocation (its closed-loop pitch flip, 6001 states)",
    "BM_LeeControlStep": "Lee's control step + allocation (the same states)",
    "BM_Allocation": "allocation alone (eqs. 8-21)",
    "BM_RegulationRun6s/gpgv:0": "6 s regulation run, geometric (eq. 7 plant, 6000 steps)",
    "BM_RegulationRun6sMetricsOnly": "6 s regulation run, geometric, metrics only (record_log false)",
    "BM_RegulationRun6s/gpgv:1": "6 s regulation run, GPGV (eq. 6 plant, 6000 steps)",
    "BM_DreSweepsBoth": "both backward DRE sweeps (translation + attitude, CVODES)",
    "BM_TrackingRun3s": "3 s SDDRE tracking run (forward loop)",
    "BM_RegulationRun6sAllEffects": "6 s regulation run, geometric, every effect on (servo, mismatch, wind, noise, delay, fault)",
}
#: A figure read against another (its ratio to it in the label): name -> (the other, what the
#: other is, the target on the ratio or None). Issue 12: every effect on costs at most 2x the ideal run.
BESIDE = {"BM_RegulationRun6sMetricsOnly": ("BM_RegulationRun6s/gpgv:0", "the logged run", None),
          "BM_RegulationRun6sAllEffects": ("BM_RegulationRun6s/gpgv:0", "the ideal run", ("<=", 2.0))}


def plain_label(r: dict[str, str]) -> str:
    """A short name for a row that carries one of the issue's targets."""
    g, f = r["group"], r["figure"]
    if g.startswith("control step"):
        ctrl = "geometric" if "geometric" in g else "GPGV"
        for prefix, what in (("p50", "median latency"), ("p99.9", "p99.9 latency"), ("heap", "heap allocations")):
            if f.startswith(prefix):
                return f"{ctrl} control step in the closed loop: {what}"
    if g == "Google Benchmark":
        return f.split(" (`", 1)[0]
    if g.startswith("campaigns"):
        return f.split(" (", 1)[0]
    if g.startswith("TPBVP"):
        return "TPBVP solve, derivation cached"
    entry = PEER_TARGETS.get(tuple(f.split(" / ")))
    return entry[1] if entry else f


UNIT_SECONDS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


# ---------------------------------------------------------------------------------------------
# formatting
# ---------------------------------------------------------------------------------------------

def fmt_time(seconds: float | None) -> str:
    if seconds is None or not math.isfinite(seconds):
        return "n/a"
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("ns", 1e-9)):
        if abs(seconds) >= scale or unit == "ns":
            v = seconds / scale
            return f"{v:.3g} {unit}" if abs(v) < 1000 else f"{v:.0f} {unit}"
    return f"{seconds:g} s"


def fmt_target(target: tuple[str, float] | None, kind: str) -> str:
    if target is None:
        return ""
    op, limit = target
    sym = {"<=": "&le;", ">=": "&ge;", "==": "="}[op]
    shown = fmt_time(limit) if kind == "time" else f"{limit:g}x" if kind == "ratio" else f"{limit:g}"
    return f"{sym} {shown}"


def met(value: float | None, target: tuple[str, float] | None) -> str:
    if target is None:
        return ""
    if value is None or not math.isfinite(value):
        return "n/a"
    op, limit = target
    ok = {"<=": value <= limit, ">=": value >= limit, "==": value == limit}[op]
    return "yes" if ok else "**no**"


def row(group: str, figure: str, value: str, target: str = "", status: str = "") -> dict[str, str]:
    return {"group": group, "figure": figure, "value": value, "target": target, "met": status}


# ---------------------------------------------------------------------------------------------
# running things
# ---------------------------------------------------------------------------------------------

def run(cmd: list[str], log: Path, **kw: Any) -> subprocess.CompletedProcess:
    print("+", " ".join(Path(c).name if i == 0 else c for i, c in enumerate(cmd)), flush=True)
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, **kw)
    log.write_text(f"$ {' '.join(cmd)}\n--- stdout\n{r.stdout}\n--- stderr\n{r.stderr}\n")
    return r


def tool(name: str) -> str:
    """A build tool from the venv beside this interpreter, else from PATH."""
    here = Path(sys.executable).parent / name
    return str(here) if here.exists() else (shutil.which(name) or name)


def build(build_dir: Path, jobs: int, raw: Path) -> None:
    cmake = tool("cmake")
    cfg = [cmake, "-S", ".", "-B", str(build_dir), "-G", "Ninja", "-DVPFLIP_BUILD_BENCH=ON",
           "-DCMAKE_BUILD_TYPE=Release"]
    ninja = tool("ninja")
    if Path(ninja).exists():
        cfg.append(f"-DCMAKE_MAKE_PROGRAM={ninja}")
    for cmd, name in ((cfg, "configure"), ([cmake, "--build", str(build_dir), "-j", str(jobs),
                                            "--target", "vpflip_bench", "vpflip_latency_tool"], "build")):
        r = run(cmd, raw / f"{name}.log")
        if r.returncode != 0:
            sys.stderr.write(r.stdout[-4000:] + r.stderr[-4000:])
            raise SystemExit(f"write_benchmarks: the {name} step failed (see build/benchmarks/{name}.log)")


def google_benchmarks(exe: Path, quick: bool, raw: Path) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    out = raw / "vpflip_bench.json"
    cmd = [str(exe), "--benchmark_format=json", f"--benchmark_out={out}", "--benchmark_out_format=json",
           "--benchmark_report_aggregates_only=true"]
    cmd += ["--benchmark_min_time=0.001", "--benchmark_repetitions=2"] if quick else ["--benchmark_repetitions=5"]
    r = run(cmd, raw / "vpflip_bench.log")
    if r.returncode != 0:
        raise SystemExit(f"write_benchmarks: vpflip_bench failed with status {r.returncode}")
    data = json.loads(out.read_text())
    medians: dict[str, dict[str, Any]] = {}
    for b in data["benchmarks"]:
        name = re.sub(r"/repeats:\d+$", "", b.get("run_name", b["name"]))
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
            continue
        if b.get("error_occurred"):
            medians[name] = {"error": b.get("error_message", "error")}
            continue
        scale = UNIT_SECONDS[b.get("time_unit", "ns")]
        entry = {"real_s": b["real_time"] * scale, "cpu_s": b["cpu_time"] * scale,
                 "repetitions": b.get("repetitions", 1),
                 "aggregate": b.get("run_type") == "aggregate"}
        if name not in medians or entry["aggregate"]:
            medians[name] = entry
    ordered = [{"name": n, **v} for n, v in medians.items()]
    for name, (partner, _, _) in BESIDE.items():  # right below the figure it is read against
        names = [b["name"] for b in ordered]
        if name in names and partner in names:
            moved = ordered.pop(names.index(name))
            ordered.insert([b["name"] for b in ordered].index(partner) + 1, moved)
    return ordered, data.get("context", {})


def latency(exe: Path, controller: str, steps: int, raw: Path, repeats: int) -> dict[str, Any]:
    """vpflip_latency `repeats` times: each percentile is the median over the runs (a shared
    machine moves the tail from run to run), max the largest, allocations the sum."""
    runs = []
    for i in range(repeats):
        out = raw / f"latency_{controller}_{i}.json"
        r = run([str(exe), "--steps", str(steps), "--controller", controller, "--json", str(out)],
                raw / f"latency_{controller}_{i}.log")
        if r.returncode != 0:
            raise SystemExit(f"write_benchmarks: vpflip_latency --controller {controller} failed "
                             f"with status {r.returncode}")
        runs.append(json.loads(out.read_text()))
    merged = dict(runs[0])
    for key in ("p50_us", "p99_us", "p999_us", "mean_us"):
        merged[key] = statistics.median(d[key] for d in runs)
    merged["max_us"] = max(d["max_us"] for d in runs)
    merged["min_us"] = min(d["min_us"] for d in runs)
    merged["allocations"] = sum(int(d["allocations"]) for d in runs)
    merged["repeats"] = repeats
    merged["p999_us_range"] = (min(d["p999_us"] for d in runs), max(d["p999_us"] for d in runs))
    bases = [d["baseline"] for d in runs if "baseline" in d]
    if bases:
        merged["baseline"] = {k: statistics.median(b[k] for b in bases) for k in ("p50_us", "p99_us", "p999_us")}
        merged["baseline"]["max_us"] = max(b["max_us"] for b in bases)
    return merged


def paced_latency(exe: Path, steps: int, raw: Path) -> dict[str, Any]:
    """vpflip_latency --paced: each step starts on a real 1 kHz tick (sleep_until), as a flight
    loop's would, so caches and the CPU's clock see the idle time between steps."""
    out = raw / "latency_geometric_paced.json"
    r = run([str(exe), "--steps", str(steps), "--paced", "--no-baseline", "--json", str(out)],
            raw / "latency_geometric_paced.log")
    if r.returncode != 0:
        raise SystemExit(f"write_benchmarks: vpflip_latency --paced failed with status {r.returncode}")
    return json.loads(out.read_text())


def tpbvp_solve(repeat: int) -> dict[str, Any]:
    import vpflip  # noqa: PLC0415  (after OPENBLAS_NUM_THREADS)

    vpflip.solve_flip_trajectory()  # warm-up: the derivation from the disk cache (or cold) into memory
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        vpflip.solve_flip_trajectory()
        times.append(time.perf_counter() - t0)
    return {"median_s": statistics.median(times), "min_s": min(times), "repeats": repeat}


def compare(quick: bool, raw: Path) -> tuple[dict[str, Any] | None, str]:
    script = ROOT / "bench" / "compare.py"
    if not script.is_file():
        return None, ("bench/compare.py is not in this checkout yet: no peer figures or ratios. "
                      "Run `make benchmarks` again once it is.")
    out = raw / "compare.json"
    out.unlink(missing_ok=True)
    cmd = [sys.executable, str(script), "--json", str(out)] + (["--quick"] if quick else [])
    r = run(cmd, raw / "compare.log")
    if r.returncode != 0 or not out.is_file():
        return None, (f"bench/compare.py exited with status {r.returncode} and wrote no figures: no peer "
                      "figures or ratios (its output is kept in build/benchmarks/compare.log).")
    try:
        return json.loads(out.read_text()), ""
    except json.JSONDecodeError as e:
        return None, f"bench/compare.py wrote a JSON file that does not parse ({e.msg}): no peer figures."


def campaign_throughput(quick: bool, raw: Path) -> tuple[dict[str, Any] | None, str]:
    try:
        import distributed  # noqa: F401, PLC0415
    except ImportError:
        return None, "the campaign extra (vpflip[campaign]: dask, pyarrow, pandas) is not installed: no throughput."
    out = raw / "campaign.json"
    out.unlink(missing_ok=True)
    size = ["--flips", "40", "--repeats", "1", "--runs", "3"] if quick else ["--flips", "400", "--repeats", "3"]
    r = run([sys.executable, str(ROOT / "bench" / "campaign_throughput.py"), "--json", str(out)] + size,
            raw / "campaign.log")
    if r.returncode != 0 or not out.is_file():
        return None, (f"bench/campaign_throughput.py exited with status {r.returncode}: no throughput figures "
                      "(its output is kept in build/benchmarks/campaign.log).")
    return json.loads(out.read_text()), ""


def campaign_rows(c: dict[str, Any]) -> list[dict[str, str]]:
    g = "campaigns (issue 13)"
    how = f"{c['flips']} flips, {c['workers']} workers, chunks of {c['chunk']}, median of the repeats"
    rows = []
    for key, label in (("campaign_flips_per_s", "6 s flips at 1 kHz through run_campaign on the default "
                        "LocalCluster (Parquet written)"),
                       ("dask_tasks_flips_per_s", "the same chunks as bare Dask tasks"),
                       ("pool_flips_per_s", "the same chunks in a ProcessPoolExecutor")):
        t = CAMPAIGN_TARGETS.get(key)
        rows.append(row(g, f"{label} ({how})", f"{c[key]:.1f} flips/s",
                        fmt_target(t, "count") + (" flips/s" if t else ""), met(c[key], t)))
    for key, label in (("dask_overhead_pct", "Dask's overhead: pool / bare Dask tasks - 1"),
                       ("campaign_overhead_pct", "the campaign's overhead (files, bookkeeping): pool / run_campaign - 1")):
        t = CAMPAIGN_TARGETS.get(key)
        rows.append(row(g, label, f"{c[key]:.1f} %", fmt_target(t, "count") + (" %" if t else ""), met(c[key], t)))
    rows.append(row(g, "where one flip's time goes: the compiled loop / the Python around it (configuration, "
                    "hover check, metrics) / the trial's scenario (sampling, validation), medians",
                    " / ".join(fmt_time(ms * 1e-3) for ms in (c["core_loop_ms"], c["metrics_only_ms"] - c["core_loop_ms"],
                                                              c["scenario_ms"]))))
    return rows


def revisions(args: argparse.Namespace) -> dict[str, Any] | None:
    """The before/after comparison: bench/compare_revisions.py run now (--compare-revisions), or
    the JSON a previous run left (make bench-compare), or None when there is none."""
    if args.no_revisions:
        return None
    path = ROOT / args.revisions_json
    if args.compare_revisions:
        cmd = [sys.executable, "bench/compare_revisions.py", "--base", args.compare_revisions,
               "--jobs", str(args.jobs), "--json", args.revisions_json]
        cmd += ["--quick"] if args.quick else ["--repeats", str(args.revisions_repeats)]
        print("+", " ".join(["python", *cmd[1:]]), flush=True)
        # Not captured: its builds take minutes, and it prints its progress and its table.
        r = subprocess.run(cmd, cwd=ROOT)
        if r.returncode != 0:
            raise SystemExit(f"write_benchmarks: bench/compare_revisions.py --base {args.compare_revisions} "
                             f"exited with status {r.returncode} (its message is above)")
    elif not path.is_file():
        return None
    return _load_bench_module("revisions_section").load(path)


def _load_bench_module(name: str):
    """A module of bench/ by file name (bench/ is not a package)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, Path(__file__).resolve().parent / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


# ---------------------------------------------------------------------------------------------
# reading compare.py's JSON generically
# ---------------------------------------------------------------------------------------------

def leaves(d: Any, path: tuple[str, ...] = ()) -> Iterable[tuple[tuple[str, ...], Any]]:
    if isinstance(d, dict):
        for k, v in d.items():
            yield from leaves(v, path + (str(k),))
    elif isinstance(d, list):
        if all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in d) and len(d) <= 6:
            yield path, d
        else:
            for i, v in enumerate(d):
                yield from leaves(v, path + (str(i),))
    else:
        yield path, d


def looks_like_path(s: str) -> bool:
    return bool(re.search(r"(^|[\s'\"(=])(/|~/|[A-Za-z]:\\)", s)) or os.sep + "home" in s


def is_ratio(key: str) -> bool:
    return re.search(r"(^|_)ratio(_|$)", key) is not None


def fmt_leaf(key: str, v: Any) -> str:
    """Format one value by the unit its key names (..._s, _ms, _us, _m, _rad, _per_s, ratio_...)."""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if v is None:
        return "n/a"
    if isinstance(v, str):
        return "(a path, not shown)" if looks_like_path(v) else v
    if isinstance(v, list):
        return "(" + ", ".join(fmt_leaf(key, x) for x in v) + ")"
    if isinstance(v, int) or (isinstance(v, float) and v.is_integer() and abs(v) < 1e15
                              and not is_ratio(key) and re.search(r"(steps|repeats|nfev|nodes|count|rows)", key)):
        return str(int(v))
    if not isinstance(v, float):
        return str(v)
    for suffix, unit in (("_m_per_s", "m/s"), ("_rad_per_s", "rad/s"), ("_per_s", "1/s")):
        if key.endswith(suffix):
            return f"{v:.2e} {unit}"
    if is_ratio(key):
        return f"{v:.3g}x" if v < 100 else f"{v:.0f}x"
    for suffix, scale in (("_us", 1e-6), ("_ms", 1e-3), ("_s", 1.0)):
        if key.endswith(suffix):
            return fmt_time(v * scale)
    for suffix, unit in (("_m", "m"), ("_rad", "rad"), ("_N_or_Nm", "N or N m"), ("_N", "N")):
        if key.endswith(suffix):
            return f"{v:.2e} {unit}"
    return f"{v:.3g}"


def summary_rows(d: Any, path: tuple[str, ...], group_of) -> list[dict[str, str]]:
    """Rows for the leaves of d; a dict holding median_<unit> (compare.py's summary of repeats) is
    folded into one row: the median as the value, the minimum and the repeats in the label."""
    rows: list[dict[str, str]] = []
    if isinstance(d, dict):
        med = next((k for k in d if k.startswith("median_")), None)
        rest = dict(d)
        if med is not None and not isinstance(d[med], (dict, list)):
            unit = med[len("median_"):]
            extra = []
            if f"min_{unit}" in d:
                extra.append(f"min {fmt_leaf(med, rest.pop(f'min_{unit}'))}")
            if "repeats" in d:
                extra.append(f"{fmt_leaf('repeats', rest.pop('repeats'))} repeats")
            label = " / ".join(path) + (f" (median; {', '.join(extra)})" if extra else " (median)")
            rows.append(row(group_of(med), label, fmt_leaf(med, rest.pop(med))))
        for k, v in rest.items():
            rows += summary_rows(v, path + (str(k),), group_of)
        return rows
    for p, v in leaves(d, path):
        rows.append(row(group_of(p[-1]), " / ".join(p), fmt_leaf(p[-1], v)))
    return rows


def compare_rows(res: dict[str, Any]) -> tuple[list[dict[str, str]], list[dict[str, str]]]:
    def group(key: str) -> str:
        return "vpflip vs peer: ratio" if is_ratio(key) else "vpflip vs peer: figure"

    timing = summary_rows(res.get("timings", {}), (), group)
    for r in timing:  # the targets on the ratios
        key = tuple(r["figure"].split(" / "))
        if key in PEER_TARGETS:
            value: Any = res.get("timings", {})
            for k in key:
                value = value.get(k) if isinstance(value, dict) else None
            target = PEER_TARGETS[key][0]
            r["target"] = fmt_target(target, "ratio")
            r["met"] = met(float(value) if isinstance(value, (int, float)) else None, target)
    for top, sub in res.items():  # any other section it may add later
        if top not in ("timings", "agreement", "config"):
            timing += summary_rows(sub, (top,), group)
    timing.sort(key=lambda r: r["group"] != "vpflip vs peer: ratio")  # ratios first, stable
    agreement = summary_rows(res.get("agreement", {}), (), lambda key: "agreement")
    return timing, agreement


# ---------------------------------------------------------------------------------------------
# the machine
# ---------------------------------------------------------------------------------------------

def cmake_cache(build_dir: Path) -> dict[str, str]:
    out = {}
    f = build_dir / "CMakeCache.txt"
    if f.is_file():
        for line in f.read_text().splitlines():
            m = re.match(r"^([A-Za-z0-9_]+):[A-Z]+=(.*)$", line)
            if m:
                out[m.group(1)] = m.group(2)
    return out


def package_version(config_dir: str | None, name: str) -> str:
    if config_dir:
        for f in glob.glob(os.path.join(config_dir, f"{name}ConfigVersion.cmake")) + \
                glob.glob(os.path.join(config_dir, f"{name.lower()}-config-version.cmake")):
            m = re.search(r'set\(PACKAGE_VERSION "([^"$]+)"\)', Path(f).read_text())
            if m:
                return m.group(1)
    return "unknown"


def machine(build_dir: Path, bench_context: dict[str, Any], load_start: float) -> list[tuple[str, str]]:
    cpuinfo = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").is_file() else ""
    model = re.search(r"^model name\s*:\s*(.+)$", cpuinfo, re.M)
    cores = re.search(r"^cpu cores\s*:\s*(\d+)$", cpuinfo, re.M)
    logical = len(re.findall(r"^processor\s*:", cpuinfo, re.M)) or os.cpu_count()
    os_release = {}
    if Path("/etc/os-release").is_file():
        for line in Path("/etc/os-release").read_text().splitlines():
            if "=" in line:
                k, v = line.split("=", 1)
                os_release[k] = v.strip().strip('"')
    cache = cmake_cache(build_dir)
    compiler = "unknown"
    for f in glob.glob(str(build_dir / "CMakeFiles" / "*" / "CMakeCXXCompiler.cmake")):
        text = Path(f).read_text()
        cid = re.search(r'set\(CMAKE_CXX_COMPILER_ID "([^"]*)"\)', text)
        ver = re.search(r'set\(CMAKE_CXX_COMPILER_VERSION "([^"]*)"\)', text)
        if cid and ver:
            compiler = f"{cid.group(1)} {ver.group(1)}"
    cxx = cache.get("CMAKE_CXX_COMPILER")
    if cxx:
        try:
            first = subprocess.run([cxx, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
            if not looks_like_path(first):
                compiler += f" (`{first.strip()}`)"
        except (OSError, IndexError):
            pass
    caches = ", ".join(f"L{c['level']} {c['type'].lower()} {c['size'] // 1024} KiB"
                       for c in bench_context.get("caches", []) if "size" in c)
    import numpy
    import scipy

    items = [
        ("date", _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")),
        ("CPU", model.group(1).strip() if model else platform.processor() or "unknown"),
        ("cores", f"{logical} logical CPUs" + (f", {cores.group(1)} cores per package" if cores else "")),
        ("clock and caches", ", ".join(x for x in (
            f"{bench_context['mhz_per_cpu']} MHz reported" if bench_context.get("mhz_per_cpu") else "",
            "frequency scaling on" if bench_context.get("cpu_scaling_enabled") else "",
            caches) if x) or "unknown"),
        ("OS", f"{os_release.get('PRETTY_NAME', platform.system())}, Linux {platform.release()}, "
               f"{platform.machine()}"),
        ("compiler", f"{compiler}, CMAKE_BUILD_TYPE={cache.get('CMAKE_BUILD_TYPE', 'unknown')}"),
        ("Eigen", package_version(cache.get("Eigen3_DIR"), "Eigen3")),
        ("SUNDIALS", package_version(cache.get("SUNDIALS_DIR"), "SUNDIALS")),
        ("Google Benchmark", package_version(cache.get("benchmark_DIR"), "benchmark")),
        ("Python", f"{platform.python_version()}, NumPy {numpy.__version__}, SciPy {scipy.__version__}, "
                   f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}"),
        ("load average (1 min)", f"{load_start:.2f} at the start, {os.getloadavg()[0]:.2f} at the end"),
    ]
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        if rev:
            items.append(("vpflip commit", rev + (" with uncommitted changes" if dirty else "")))
    except OSError:
        pass
    return items


# ---------------------------------------------------------------------------------------------
# the document
# ---------------------------------------------------------------------------------------------

def table(rows: list[dict[str, str]], with_targets: bool) -> list[str]:
    if with_targets:
        lines = ["| group | figure | median / value | target | met |", "| --- | --- | --- | --- | --- |"]
        lines += [f"| {r['group']} | {r['figure']} | {r['value']} | {r['target']} | {r['met']} |" for r in rows]
    else:
        lines = ["| figure | value |", "| --- | --- |"]
        lines += [f"| {r['figure']} | {r['value']} |" for r in rows]
    return lines


def check_no_paths(text: str) -> None:
    bad = [str(ROOT), str(Path.home()), os.path.realpath(ROOT)]
    hits = [b for b in bad if b and b != "/" and b in text]
    m = re.search(r"(?<![\w.`-])/(usr|home|root|tmp|work|opt|var|etc|proc|mnt|srv|lib)\b", text)
    if hits or m:
        raise SystemExit("write_benchmarks: refusing to write a filesystem path into BENCHMARKS.md: "
                         + (m.group(0) if m else "the repository path"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--build-dir", default="build/bench", help="C++ build folder, relative to the repository")
    ap.add_argument("--out", default="BENCHMARKS.md", help="output file, relative to the repository")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--latency-steps", type=int, default=100000)
    ap.add_argument("--no-build", action="store_true", help="use the executables already built")
    ap.add_argument("--quick", action="store_true", help="smoke run: figures not representative")
    ap.add_argument("--revisions-json", default="build/benchmarks/revisions.json",
                    help="bench/compare_revisions.py's JSON, relative to the repository: rendered as the "
                         "section \"Before and after the closed-loop redesign\" when it exists")
    ap.add_argument("--compare-revisions", metavar="BASE",
                    help="run bench/compare_revisions.py --base BASE first (two builds; minutes)")
    ap.add_argument("--revisions-repeats", type=int, default=9,
                    help="interleaved repeats for --compare-revisions (default 9)")
    ap.add_argument("--no-revisions", action="store_true", help="leave the before/after section out")
    args = ap.parse_args(argv)
    if args.compare_revisions and args.no_revisions:
        ap.error("--compare-revisions and --no-revisions exclude each other")

    build_dir = (ROOT / args.build_dir).resolve()
    raw = ROOT / "build" / ("benchmarks-quick" if args.quick else "benchmarks")  # raw outputs (scratch)
    raw.mkdir(parents=True, exist_ok=True)
    load_start = os.getloadavg()[0]
    t_start = time.perf_counter()
    if not args.no_build:
        build(build_dir, args.jobs, raw)
    bench_exe, latency_exe = build_dir / "bench" / "vpflip_bench", build_dir / "bench" / "vpflip_latency"
    for exe in (bench_exe, latency_exe):
        if not exe.is_file():
            raise SystemExit(f"write_benchmarks: {exe.name} is not built (run `{COMMAND}`)")

    steps = 2000 if args.quick else args.latency_steps
    lat = {c: latency(latency_exe, c, steps, raw, 1 if args.quick else 5) for c in ("geometric", "gpgv")}
    paced = paced_latency(latency_exe, 500 if args.quick else 10000, raw)
    benches, context = google_benchmarks(bench_exe, args.quick, raw)
    print("+ TPBVP solves (vpflip.solve_flip_trajectory)", flush=True)
    tp = tpbvp_solve(2 if args.quick else 7)
    cmp_res, cmp_note = compare(args.quick, raw)
    print("+ campaign throughput (bench/campaign_throughput.py)", flush=True)
    camp_res, camp_note = campaign_throughput(args.quick, raw)
    rev_res = revisions(args)

    rows: list[dict[str, str]] = []
    for c, d in lat.items():
        g = f"control step, closed loop ({'geometric' if c == 'geometric' else 'GPGV'})"
        for key, label in (("p50_us", "p50"), ("p99_us", "p99"), ("p999_us", "p99.9"), ("max_us", "max"),
                           ("mean_us", "mean"), ("min_us", "min")):
            target = LATENCY_TARGETS.get((c, key))
            how = (f"median over {d['repeats']} runs" if key not in ("max_us", "min_us")
                   else "over all runs") if d["repeats"] > 1 else "one run"
            if key == "p999_us" and d["repeats"] > 1:
                lo, hi = d["p999_us_range"]
                how += f", from {fmt_time(lo * 1e-6)} to {fmt_time(hi * 1e-6)}"
            rows.append(row(g, f"{label} of {d['steps']} steps (vpflip_latency, {how})", fmt_time(d[key] * 1e-6),
                            fmt_target(target, "time"), met(d[key] * 1e-6, target)))
        if "baseline" in d:  # the same timing of fixed, branch-free work: the machine's jitter floor
            b = d["baseline"]
            rows.append(row(g, "machine floor: a fixed workload (6x6 products) of the same median, timed "
                            "the same way; p50 / p99 / p99.9 / max",
                            " / ".join(fmt_time(b[k] * 1e-6) for k in ("p50_us", "p99_us", "p999_us", "max_us"))))
        target = LATENCY_TARGETS.get((c, "allocations"))
        counted = "operator new and malloc" if d.get("allocator_counts_malloc") else "operator new"
        rows.append(row(g, f"heap allocations inside the step calls ({counted} counted, warm-up included)",
                        str(d["allocations"]), fmt_target(target, "count"), met(float(d["allocations"]), target)))
    rows.append(row("control step, paced at 1 kHz (geometric)",
                    f"p50 / p99 / p99.9 / max of {paced['steps']} steps, each on a real 1 ms tick "
                    f"({paced['missed_ticks']} ticks missed; heap allocations {paced['allocations']})",
                    " / ".join(fmt_time(paced[k] * 1e-6) for k in ("p50_us", "p99_us", "p999_us", "max_us"))))
    for b in benches:
        name = b["name"]
        label = BENCH_LABELS.get(name, name)
        if "error" in b:
            rows.append(row("Google Benchmark", f"{label} (`{name}`)", "error: " + b["error"]))
            continue
        target = BENCH_TARGETS.get(name)
        reps = f"median of {b['repetitions']}" if b["aggregate"] else "1 run"
        partner, what, ratio_target = BESIDE.get(name, (None, "", None))
        beside = next((o for o in benches if o["name"] == partner and "real_s" in o), None)
        if beside is not None:  # e.g. the metrics-only run read against the logged one
            reps += f"; {b['real_s'] / beside['real_s']:.3f}x {what}"
        rows.append(row("Google Benchmark", f"{label} (`{name}`, {reps}; cpu {fmt_time(b['cpu_s'])})",
                        fmt_time(b["real_s"]), fmt_target(target, "time"), met(b["real_s"], target)))
        if beside is not None and ratio_target is not None:
            ratio = b["real_s"] / beside["real_s"]
            rows.append(row("Google Benchmark", f"{label} / {BENCH_LABELS.get(partner, partner)} "
                            f"(`{name}` / `{partner}`, medians)", f"{ratio:.3f}",
                            fmt_target(ratio_target, "ratio"), met(ratio, ratio_target)))
    rows.append(row("TPBVP (section 4)", f"vpflip.solve_flip_trajectory, derivation cached (median of "
                    f"{tp['repeats']}; min {fmt_time(tp['min_s'])})", fmt_time(tp["median_s"]),
                    fmt_target(TPBVP_TARGET, "time"), met(tp["median_s"], TPBVP_TARGET)))
    if camp_res is not None:
        rows += campaign_rows(camp_res)
    agreement: list[dict[str, str]] = []
    if cmp_res is not None:
        t_rows, agreement = compare_rows(cmp_res)
        rows += t_rows

    missed = [r for r in rows if r["met"] == "**no**"]
    lines = ["# vpflip benchmarks", "",
             f"Generated by `{COMMAND}` (bench/write_benchmarks.py); every figure below was measured by "
             "that command on the machine described at the end. Do not edit by hand: run the command "
             "again."]
    if args.quick:
        lines += ["", "**Quick smoke run (`--quick`): tiny repetitions and sizes; these figures are not "
                  "representative.**"]
    targeted = [r for r in rows if r["met"] in ("yes", "**no**")]
    lines += ["", "## The targets", "",
              f"{sum(r['met'] == 'yes' for r in targeted)} of {len(targeted)} met. Each row is also in the "
              "full table below, with how it was measured.", "",
              "| figure | measured | target | met |", "| --- | --- | --- | --- |"]
    lines += [f"| {plain_label(r)} | {r['value']} | {r['target']} | {r['met']} |" for r in targeted]
    lines += ["", "## Figures", "",
              "Times are wall-clock medians unless the row says otherwise (p99, max, ...). "
              "`vpflip_latency` times only the control step (controller update + allocation) of a "
              "1 kHz closed loop flying the paper's regulation flip (section 6-2; episodes of the 6 s "
              "run repeated, the plant integrated between the steps, not paced), with "
              "`std::chrono::steady_clock` per step; the allocations are counted around each step "
              "call by a replaced global allocator. Google Benchmark figures are medians over the "
              "repetitions noted. The machine is shared: tail figures (p99.9, max) include preemption "
              "by other processes. The \"machine floor\" rows time a fixed, branch-free workload of "
              "the same median in the same way: its tail is the machine's own jitter, so the step's "
              "tail can be read against it.", ""]
    lines += table(rows, with_targets=True)
    lines += ["", f"Targets met: {sum(r['met'] == 'yes' for r in rows)} of "
              f"{sum(r['met'] in ('yes', '**no**') for r in rows)}"
              + (f"; missed: {', '.join(r['figure'] for r in missed)}." if missed else ".")]
    if cmp_note:
        lines += ["", f"Note: {cmp_note}"]
    if camp_note:
        lines += ["", f"Note: {camp_note}"]
    if agreement:
        lines += ["", "## Agreement with the peer (bench/compare.py)", "",
                  "The peer is the same computation in NumPy/SciPy (bench/peer.py); these differences "
                  "show that the timings above compare the same thing.", ""]
        lines += table(agreement, with_targets=False)
    if rev_res is not None:
        lines += _load_bench_module("revisions_section").render(rev_res)
    lines += ["", "## Machine", ""]
    lines += [f"- {k}: {v}" for k, v in machine(build_dir, context, load_start)]
    lines += ["", "## Regenerate", "", "```", COMMAND, "```", "",
              "It builds the benchmarks (Release), runs `vpflip_bench --benchmark_format=json`, "
              f"`vpflip_latency --json` ({args.latency_steps if not args.quick else steps} steps per "
              "controller), the TPBVP solves and `python bench/compare.py --json`, then rewrites this "
              f"file. This run took {time.perf_counter() - t_start:.0f} s."]
    if rev_res is not None:
        lines += ["", "The section \"Before and after the closed-loop redesign\" comes from "
                  "bench/compare_revisions.py (its own command is quoted there); `make bench-compare` "
                  "measures it again and rewrites this file with it."]
    lines += [""]
    text = "\n".join(lines)
    check_no_paths(text)
    out = ROOT / args.out
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, out)  # never a half-written BENCHMARKS.md
    print(f"wrote {args.out}: {len(rows)} figures, {len(missed)} targets missed")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
