#!/usr/bin/env python3
"""The overhead of vpflip.simulate() over its own C++ loop, for one revision's package.

    python bench/revision_simulate.py --package-dir DIR [--calls K]

Run by bench/compare_revisions.py in a fresh process per revision and repeat: DIR holds that
revision's `vpflip` package with its freshly built `_core` module, and is put first on sys.path,
so this process imports exactly that revision (checked: an installed vpflip must not answer).
Times K calls of vpflip.simulate("regulation-geometric") after one warm-up call (the first call
reads the scenario files and fills caches; a loop of many runs does not pay that) and prints one
JSON object: per call the total time, metrics["wall_time_s"] (the C++ loop) and their difference
(the Python-side overhead), and the medians of the three.
When the revision's simulate() takes record_log (the head does, the base does not), it also
times simulate(..., record_log=False), each such call right after a logged one, so that load
drifts hit both alike.
This script imports only the standard library before vpflip; it knows nothing of the caller.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy (DESIGN.md)

import argparse  # noqa: E402
import inspect  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Callable  # noqa: E402

SCENARIO = "regulation-geometric"


def timed_call(call: Callable[[], Any]) -> dict[str, float]:
    """One simulate() call: its total wall time, the C++ loop's and the difference [s]."""
    t0 = time.perf_counter()
    r = call()
    total = time.perf_counter() - t0
    if not r.ok:
        raise SystemExit(f"revision_simulate: {SCENARIO} failed: {r.message}")
    loop = float(r.metrics["wall_time_s"])
    return {"total_s": total, "cpp_loop_s": loop, "overhead_s": total - loop}


def medians(calls: list[dict[str, float]]) -> dict[str, Any]:
    return {**{f"median_{k}": statistics.median(c[k] for c in calls) for k in calls[0]},
            "calls": calls}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--package-dir", required=True, type=Path,
                    help="folder holding the revision's vpflip package (with its built _core)")
    ap.add_argument("--calls", type=int, default=11, help="timed calls after the warm-up")
    args = ap.parse_args(argv)
    if args.calls < 1:
        raise SystemExit(f"revision_simulate: --calls must be >= 1, got {args.calls}")
    pkg_dir = args.package_dir.resolve()
    if not (pkg_dir / "vpflip" / "__init__.py").is_file():
        raise SystemExit(f"revision_simulate: --package-dir has no vpflip package: {pkg_dir}")
    sys.path.insert(0, str(pkg_dir))

    import vpflip  # noqa: PLC0415  (from the revision's folder, after sys.path and OPENBLAS_NUM_THREADS)

    for mod in (vpflip, vpflip._core):
        if not Path(mod.__file__).resolve().is_relative_to(pkg_dir):
            raise SystemExit(f"revision_simulate: imported {mod.__name__} from {mod.__file__}, "
                             f"not from --package-dir {pkg_dir}")

    metrics_mode = "record_log" in inspect.signature(vpflip.simulate).parameters
    logged: Callable[[], Any] = lambda: vpflip.simulate(SCENARIO)  # noqa: E731
    metrics_only: Callable[[], Any] = lambda: vpflip.simulate(SCENARIO, record_log=False)  # noqa: E731
    timed_call(logged)  # warm-up (scenario files, first-touch of the module's pages)
    if metrics_mode:
        timed_call(metrics_only)
    runs: dict[str, list[dict[str, float]]] = {"logged": []}
    if metrics_mode:
        runs["metrics_only"] = []
    for _ in range(args.calls):
        runs["logged"].append(timed_call(logged))
        if metrics_mode:
            runs["metrics_only"].append(timed_call(metrics_only))
    print(json.dumps({"scenario": SCENARIO, "vpflip": getattr(vpflip, "__version__", "unknown"),
                      **{k: medians(v) for k, v in runs.items()}}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
