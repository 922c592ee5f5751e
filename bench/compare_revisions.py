#!/usr/bin/env python3
"""The same performance figures at two revisions, measured side by side on this machine.

    .venv/bin/python bench/compare_revisions.py [--base REV] [--repeats N] [--json OUT] [--quick]

The base (default 5d963e6, before the closed-loop redesign) is checked out with
`git worktree add --detach build/revisions/src-<sha7> REV` (reused when present) and built into
build/revisions/build-<sha7>; the head is this repository's working tree (uncommitted changes
included), built into build/revisions/build-head. Both are CMake Release builds (Ninja) of
`vpflip_bench` and the module `_core`, kept incremental; neither touches the folders `make` uses.

Figures, each the median over N repeats (a repeat measures every figure once per revision; the
revisions alternate, base first in even repeats and head first in odd ones, so load drifts on
this shared machine hit both alike):
  (a) BM_GeometricControlStep, (b) BM_RegulationRun6s/gpgv:0 (geometric 6 s run),
  (c) BM_RegulationRun6s/gpgv:1 (GPGV 6 s run), (d) BM_DreSweepsBoth: one `vpflip_bench
      --benchmark_filter=^NAME$ --benchmark_repetitions=1` per repeat (BM_DreSweepsBoth keeps the
      10 repetitions it defines, and its median is taken);
  (e) vpflip.simulate("regulation-geometric"): a fresh Python process per revision and repeat
      (bench/revision_simulate.py) imports that revision's python/vpflip with its own _core,
      copied into build/revisions/py-<label>/ (never into the sources git sees); the medians of
      the total call, of metrics["wall_time_s"] (the C++ loop) and of their difference (the
      overhead) over its calls;
  (f) figures only one revision has (the head's BM_RegulationRun6sMetricsOnly and
      simulate(..., record_log=False)), listed next to the figure they compare with.
Ratio = head / base of the medians; a figure more than 5 % worse (ratio > 1.05) is marked. Beside
it, the median of each repeat's own head / base ("paired": the two ran back to back).
--json OUT: every figure (base and head medians, the ratio, each repeat's values, the unit), the
machine (CPU, cores, load averages at the start and the end), the base sha, the head's
`git describe --always --dirty`, and how long the builds and the measurement took.
--quick: a smoke run (2 repeats, tiny benchmark min_time, 2 simulate() calls); not representative.
Timings depend on the machine and its load; nothing here asserts them.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # inherited by every child process

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import datetime as _dt  # noqa: E402
import json  # noqa: E402
import re  # noqa: E402
import shlex  # noqa: E402
import shutil  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
WORK = ROOT / "build" / "revisions"  # worktree, builds, staged packages, logs: scratch
DEFAULT_BASE = "5d963e6"
LIMIT_RATIO = 1.05  # the redesign may be at most 5 % worse on any figure
TAIL = 3000  # characters of a failed command's output quoted in the error

UNIT_SCALE = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


@dataclasses.dataclass(frozen=True)
class Figure:
    key: str
    label: str
    unit: str  # the unit the values are stored and shown in
    bench: str | None = None  # a Google Benchmark name, or None for a simulate() figure
    next_to: str | None = None  # the key of the figure it is shown beside (one-revision figures)
    required: bool = True  # both revisions must have it


FIGURES = (
    Figure("geometric_step", "geometric control step + allocation", "us", "BM_GeometricControlStep"),
    Figure("run6s_geometric", "6 s regulation run, geometric (logged)", "ms", "BM_RegulationRun6s/gpgv:0"),
    Figure("run6s_geometric_metrics_only", "6 s regulation run, geometric, metrics only", "ms",
           "BM_RegulationRun6sMetricsOnly", next_to="run6s_geometric", required=False),
    Figure("run6s_gpgv", "6 s regulation run, GPGV", "ms", "BM_RegulationRun6s/gpgv:1"),
    Figure("dre_sweeps_both", "both backward DRE sweeps", "ms", "BM_DreSweepsBoth"),
    Figure("simulate_total", "simulate(): the whole call", "ms"),
    Figure("simulate_cpp_loop", "simulate(): its C++ loop (wall_time_s)", "ms"),
    Figure("simulate_overhead", "simulate(): overhead over the C++ loop", "ms"),
    Figure("simulate_metrics_only_total", "simulate(record_log=False): the whole call", "ms",
           next_to="simulate_total", required=False),
    Figure("simulate_metrics_only_overhead", "simulate(record_log=False): overhead over the C++ loop",
           "ms", next_to="simulate_overhead", required=False),
)
#: simulate() figures by the key of bench/revision_simulate.py's output: (run, median key).
SIMULATE_SOURCES = {
    "simulate_total": ("logged", "median_total_s"),
    "simulate_cpp_loop": ("logged", "median_cpp_loop_s"),
    "simulate_overhead": ("logged", "median_overhead_s"),
    "simulate_metrics_only_total": ("metrics_only", "median_total_s"),
    "simulate_metrics_only_overhead": ("metrics_only", "median_overhead_s"),
}


@dataclasses.dataclass
class Revision:
    label: str  # "base" or "head"
    src: Path  # the source tree
    build: Path  # its CMake build folder
    sha: str
    describe: str
    benchmarks: frozenset[str] = frozenset()  # what its vpflip_bench has
    build_time_s: float = 0.0

    @property
    def bench_exe(self) -> Path:
        return self.build / "bench" / "vpflip_bench"

    @property
    def package_dir(self) -> Path:
        return WORK / f"py-{self.label}"


# ---------------------------------------------------------------------------------------------
# running things
# ---------------------------------------------------------------------------------------------

def rel(p: Path | str) -> str:
    """A path as the repository sees it (never this machine's absolute path in output)."""
    try:
        return str(Path(p).resolve().relative_to(ROOT))
    except ValueError:
        return Path(p).name


def run(cmd: list[str], what: str, log: Path | None = None, cwd: Path = ROOT) -> str:
    """Runs cmd; its stdout. A failure exits with the command's status and its output's tail."""
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    if log is not None:
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text(f"$ {shlex.join(cmd)}\n--- stdout\n{r.stdout}\n--- stderr\n{r.stderr}\n")
    if r.returncode != 0:
        tail = (r.stdout[-TAIL:] + "\n" + r.stderr[-TAIL:]).strip()
        where = f" (full output in {rel(log)})" if log is not None else ""
        raise SystemExit(f"compare_revisions: {what} failed with status {r.returncode}{where}:\n{tail}")
    return r.stdout


def git(*args: str, cwd: Path = ROOT) -> str:
    return run(["git", *args], f"git {' '.join(args)}", cwd=cwd).strip()


def tool(name: str) -> str:
    """A build tool from the venv beside this interpreter, else from PATH."""
    here = Path(sys.executable).parent / name
    found = str(here) if here.exists() else shutil.which(name)
    if not found:
        raise SystemExit(f"compare_revisions: {name} is neither beside {rel(sys.executable)} nor on PATH "
                         "(run `make venv`)")
    return found


# ---------------------------------------------------------------------------------------------
# the two revisions: sources and builds
# ---------------------------------------------------------------------------------------------

def base_source(rev: str) -> Revision:
    """The base's worktree build/revisions/src-<sha7>, added detached at rev when missing."""
    found = subprocess.run(["git", "rev-parse", "--verify", "--quiet", f"{rev}^{{commit}}"], cwd=ROOT,
                           capture_output=True, text=True)
    if found.returncode != 0:
        raise SystemExit(f"compare_revisions: --base {rev!r} names no commit of this repository")
    sha = found.stdout.strip()
    src = WORK / f"src-{sha[:7]}"
    if (src / ".git").exists():
        at = git("rev-parse", "HEAD", cwd=src)
        if at != sha:  # reused, so it must still be the commit its name says
            raise SystemExit(f"compare_revisions: the worktree {rel(src)} is at {at[:7]}, not at the base "
                             f"{sha[:7]}: remove it (git worktree remove {rel(src)}) and run again")
    else:
        WORK.mkdir(parents=True, exist_ok=True)
        run(["git", "worktree", "add", "--detach", str(src), sha], f"git worktree add of the base {rev}",
            WORK / "logs" / "worktree.log")
    return Revision("base", src, WORK / f"build-{sha[:7]}", sha, git("describe", "--always", sha))


def head_source() -> Revision:
    return Revision("head", ROOT, WORK / "build-head", git("rev-parse", "HEAD"),
                    git("describe", "--always", "--dirty"))


def build(r: Revision, jobs: int) -> None:
    """Configure (cheap when cached) and build vpflip_bench and _core, incrementally."""
    cmake, ninja, py = tool("cmake"), tool("ninja"), sys.executable
    pybind11_dir = run([py, "-m", "pybind11", "--cmakedir"], "python -m pybind11 --cmakedir").strip()
    t0 = time.perf_counter()
    print(f"+ build {r.label} ({r.describe}) in {rel(r.build)}", flush=True)
    run([cmake, "-S", str(r.src), "-B", str(r.build), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
         f"-DCMAKE_MAKE_PROGRAM={ninja}", "-DVPFLIP_BUILD_BENCH=ON", "-DVPFLIP_BUILD_PYTHON=ON",
         f"-Dpybind11_DIR={pybind11_dir}", f"-DPython_EXECUTABLE={py}"],
        f"configuring the {r.label}", WORK / "logs" / f"{r.label}-configure.log")
    run([cmake, "--build", str(r.build), "-j", str(jobs), "--target", "vpflip_bench", "_core"],
        f"building the {r.label}", WORK / "logs" / f"{r.label}-build.log")
    r.build_time_s = time.perf_counter() - t0
    print(f"  {r.build_time_s:.0f} s", flush=True)


def stage_package(r: Revision) -> None:
    """build/revisions/py-<label>/vpflip: the revision's python/vpflip, its built _core and
    docs/readings.md (the package reads it), refreshed each run. Outside every source tree."""
    modules = sorted(r.build.glob("_core*.so")) or sorted(r.build.rglob("_core*.so"))
    if len(modules) != 1:
        raise SystemExit(f"compare_revisions: expected one built _core*.so in {rel(r.build)}, found "
                         f"{len(modules)}")
    dest = r.package_dir / "vpflip"
    shutil.rmtree(r.package_dir, ignore_errors=True)
    shutil.copytree(r.src / "python" / "vpflip", dest,
                    ignore=shutil.ignore_patterns("__pycache__", "_core*.so", "readings.md"))
    shutil.copy2(modules[0], dest / modules[0].name)
    readings = r.src / "docs" / "readings.md"
    if readings.is_file():
        shutil.copy2(readings, dest / "readings.md")


def list_benchmarks(r: Revision) -> None:
    out = run([str(r.bench_exe), "--benchmark_list_tests=true"], f"listing the {r.label}'s benchmarks")
    # Benchmarks that set Repetitions(n) in the code are listed as NAME/repeats:n.
    r.benchmarks = frozenset(re.sub(r"/repeats:\d+$", "", n.strip()) for n in out.splitlines() if n.strip())


# ---------------------------------------------------------------------------------------------
# measuring
# ---------------------------------------------------------------------------------------------

def google_benchmark(r: Revision, name: str, min_time: float | None) -> float:
    """One run of one benchmark: its median real time [s] (the run itself when it has no
    repetitions, the median aggregate when the code gives it some)."""
    cmd = [str(r.bench_exe), f"--benchmark_filter=^{re.escape(name)}(/repeats:[0-9]+)?$",
           "--benchmark_format=json", "--benchmark_repetitions=1"]
    if min_time is not None:
        cmd.append(f"--benchmark_min_time={min_time:g}")
    data = json.loads(run(cmd, f"{name} of the {r.label}"))
    runs = [b for b in data.get("benchmarks", [])
            if re.sub(r"/repeats:\d+$", "", b.get("run_name", b["name"])) == name]
    for b in runs:
        if b.get("error_occurred"):
            raise SystemExit(f"compare_revisions: {name} of the {r.label} reported an error: "
                             f"{b.get('error_message', '?')}")
    med = [b for b in runs if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median"]
    iters = [b for b in runs if b.get("run_type", "iteration") == "iteration"]
    chosen = med or iters
    if not chosen:
        raise SystemExit(f"compare_revisions: {name} of the {r.label} gave no result "
                         f"(benchmarks in its output: {[b['name'] for b in data.get('benchmarks', [])]})")
    values = [b["real_time"] * UNIT_SCALE[b.get("time_unit", "ns")] for b in chosen]
    return statistics.median(values)


def simulate_figures(r: Revision, calls: int) -> dict[str, float]:
    """bench/revision_simulate.py in a fresh process for this revision: {figure key: seconds}."""
    cmd = [sys.executable, str(ROOT / "bench" / "revision_simulate.py"), "--package-dir",
           str(r.package_dir), "--calls", str(calls)]
    out = json.loads(run(cmd, f"simulate() of the {r.label} (bench/revision_simulate.py)"))
    return {key: float(out[run_name][median]) for key, (run_name, median) in SIMULATE_SOURCES.items()
            if run_name in out}


def measure(revs: dict[str, Revision], repeats: int, min_time: float | None,
            calls: int) -> dict[str, dict[str, list[float]]]:
    """values[figure key][revision label] = one value [s] per repeat, interleaved."""
    values: dict[str, dict[str, list[float]]] = {f.key: {label: [] for label in revs} for f in FIGURES}
    benches = [f for f in FIGURES if f.bench is not None]
    for f in benches:
        have = [label for label, r in revs.items() if f.bench in r.benchmarks]
        if f.required and len(have) != len(revs):
            missing = [label for label in revs if label not in have]
            raise SystemExit(f"compare_revisions: benchmark {f.bench} is missing from the "
                             f"{' and '.join(missing)}'s vpflip_bench")
    for i in range(repeats):
        order = ["base", "head"] if i % 2 == 0 else ["head", "base"]
        t0 = time.perf_counter()
        for f in benches:
            for label in order:
                if f.bench in revs[label].benchmarks:
                    values[f.key][label].append(google_benchmark(revs[label], f.bench, min_time))
        for label in order:
            for key, v in simulate_figures(revs[label], calls).items():
                values[key][label].append(v)
        print(f"  repeat {i + 1}/{repeats} ({' then '.join(order)}): {time.perf_counter() - t0:.0f} s",
              flush=True)
    return values


# ---------------------------------------------------------------------------------------------
# the result
# ---------------------------------------------------------------------------------------------

def machine_context() -> dict[str, Any]:
    cpuinfo = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").is_file() else ""
    model = re.search(r"^model name\s*:\s*(.+)$", cpuinfo, re.M)
    cores = re.search(r"^cpu cores\s*:\s*(\d+)$", cpuinfo, re.M)
    return {"cpu_model": model.group(1).strip() if model else "unknown",
            "logical_cpus": len(re.findall(r"^processor\s*:", cpuinfo, re.M)) or os.cpu_count(),
            "cores_per_package": int(cores.group(1)) if cores else None}


def summarise(values: dict[str, dict[str, list[float]]], repeats: int) -> list[dict[str, Any]]:
    by_key = {f.key: f for f in FIGURES}
    out = []
    for f in FIGURES:
        scale = UNIT_SCALE[f.unit]
        v = {label: [x / scale for x in xs] for label, xs in values[f.key].items()}
        med = {label: statistics.median(xs) if xs else None for label, xs in v.items()}
        if med["base"] is None and med["head"] is None:
            continue
        ratio = med["head"] / med["base"] if med["base"] and med["head"] is not None else None
        # Each repeat's head / base: the two ran next to each other, so a load change between
        # repeats (this machine's is bimodal) cancels; shown beside the ratio of the medians.
        paired = ([h / b for h, b in zip(v["head"], v["base"])] if v["base"] and v["head"] else [])
        entry: dict[str, Any] = {
            "key": f.key, "label": f.label, "unit": f.unit, "benchmark": f.bench,
            "base_median": med["base"], "head_median": med["head"], "ratio_head_over_base": ratio,
            "ratio_paired_median": statistics.median(paired) if paired else None,
            "ratio_paired_range": [min(paired), max(paired)] if paired else None,
            "repeats": {label: len(xs) for label, xs in v.items()},
            "base_values": v["base"], "head_values": v["head"],
            "worse_than_limit": ratio is not None and ratio > LIMIT_RATIO}
        if f.next_to is not None:
            other = by_key[f.next_to]
            beside = statistics.median(values[other.key]["head"]) / UNIT_SCALE[f.unit] \
                if values[other.key]["head"] else None
            entry["next_to"] = other.key
            entry["ratio_head_over_next_to"] = (med["head"] / beside if beside and med["head"] is not None
                                                else None)
        out.append(entry)
    if any(e["repeats"]["head"] not in (0, repeats) or e["repeats"]["base"] not in (0, repeats) for e in out):
        raise SystemExit("compare_revisions: a figure has fewer values than --repeats (see the JSON)")
    return out


def fmt(v: float | None) -> str:
    return "n/a" if v is None else f"{v:.4g}"


def print_table(res: dict[str, Any]) -> None:
    print()
    base = res["base"]
    named = f" ({base['rev']})" if base["rev"] != base["sha"][:7] else ""
    print(f"base {base['sha'][:7]}{named} vs head {res['head']['describe']}, "
          f"median of {res['config']['repeats']} interleaved repeats, {res['machine']['cpu_model']}, "
          f"load {res['machine']['load_average_start'][0]:.2f} -> {res['machine']['load_average_end'][0]:.2f}")
    w = max(len(f["label"]) for f in res["figures"])
    print(f"  {'figure':{w}s} {'unit':>4s} {'base':>10s} {'head':>10s} {'head/base':>10s} {'paired':>7s}")
    for f in res["figures"]:
        ratio, paired = f["ratio_head_over_base"], f["ratio_paired_median"]
        shown = f"{ratio:.3f}" if ratio is not None else "n/a"
        shown += f" {paired:7.3f}" if paired is not None else f" {'':7s}"
        note = "  WORSE than 5 %" if f["worse_than_limit"] else ""
        if f.get("next_to") and f.get("ratio_head_over_next_to") is not None:
            note += f"  ({f['ratio_head_over_next_to']:.3f}x {f['next_to']}, head)"
        print(f"  {f['label']:{w}s} {f['unit']:>4s} {fmt(f['base_median']):>10s} {fmt(f['head_median']):>10s} "
              f"{shown:>18s}{note}")


def command_line(argv: list[str]) -> str:
    """This run's command as one could type it in the repository (paths made relative)."""
    shown = [rel(a) if os.path.isabs(a) else a for a in argv]
    return shlex.join(["python", "bench/compare_revisions.py", *shown])


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The options, checked; --quick replaces --repeats and --calls by its own (2 each)."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--base", default=DEFAULT_BASE, help=f"the base revision (default {DEFAULT_BASE})")
    ap.add_argument("--repeats", type=int, default=9, help="interleaved repeats per figure (default 9)")
    ap.add_argument("--json", metavar="OUT", type=Path, help="write every figure to OUT as JSON")
    ap.add_argument("--quick", action="store_true", help="smoke run: 2 repeats, tiny min_time; not representative")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2, help="parallel build jobs")
    ap.add_argument("--calls", type=int, default=11, help="simulate() calls per process and repeat (default 11)")
    ap.add_argument("--no-build", action="store_true", help="use the builds already in build/revisions/")
    args = ap.parse_args(argv)
    for name, v in (("--repeats", args.repeats), ("--jobs", args.jobs), ("--calls", args.calls)):
        if v < 1:
            ap.error(f"{name} must be >= 1, got {v}")
    if args.quick:
        args.repeats, args.calls = 2, 2
    return args


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse_args(argv)
    repeats, calls = args.repeats, args.calls
    min_time = 0.001 if args.quick else None  # None: Google Benchmark's default (0.5 s)

    load_start = list(os.getloadavg())
    t_start = time.perf_counter()
    revs = {"base": base_source(args.base), "head": head_source()}
    for r in revs.values():
        if not args.no_build:
            build(r, args.jobs)
        if not r.bench_exe.is_file():
            raise SystemExit(f"compare_revisions: {rel(r.bench_exe)} is not built (run without --no-build)")
        stage_package(r)
        list_benchmarks(r)
    t_measure = time.perf_counter()
    print(f"+ measuring: {repeats} interleaved repeats", flush=True)
    values = measure(revs, repeats, min_time, calls)
    t_end = time.perf_counter()

    res: dict[str, Any] = {
        "tool": "bench/compare_revisions.py",
        "command": command_line(argv),
        "date": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "base": {"rev": args.base, "sha": revs["base"].sha, "describe": revs["base"].describe},
        "head": {"sha": revs["head"].sha, "describe": revs["head"].describe, "source": "the working tree"},
        "config": {"repeats": repeats, "quick": args.quick, "limit_ratio": LIMIT_RATIO,
                   "benchmark_min_time_s": min_time, "simulate_calls_per_process": calls,
                   "openblas_num_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
                   "python": sys.version.split()[0]},
        "machine": {**machine_context(), "load_average_start": load_start,
                    "load_average_end": list(os.getloadavg())},
        "timings_s": {"build_base": revs["base"].build_time_s, "build_head": revs["head"].build_time_s,
                      "measure": t_end - t_measure, "total": t_end - t_start},
        "figures": summarise(values, repeats),
    }
    print_table(res)
    print(f"\nbuilds {res['timings_s']['build_base']:.0f} s (base) + {res['timings_s']['build_head']:.0f} s "
          f"(head), measuring {res['timings_s']['measure']:.0f} s")
    if args.json:
        out = args.json if args.json.is_absolute() else ROOT / args.json
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(out.name + ".tmp")
        tmp.write_text(json.dumps(res, indent=2, allow_nan=False) + "\n")
        os.replace(tmp, out)
        print(f"wrote {rel(out)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
