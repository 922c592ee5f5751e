"""What ``vpflip bench`` times, in this process: the control steps, the backward sweeps of the
tracking run along a smooth flip reference, and a whole 6 s regulation run."""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

from vpflip import _core
from vpflip.core_config import build
from vpflip.state import EULER, POSITION, RATES, VELOCITY
from vpflip.scenario import Scenario, load_scenario
from vpflip.simulation import simulate

__all__ = ["bench_figures", "smooth_flip_reference"]


def smooth_flip_reference(s: Scenario, *, tf: float = 3.0, n: int = 3001) -> _core.ReferenceTrajectory:
    """A smooth roll flip of pi from the origin to the scenario's target in tf [s] (cosine blend),
    at rest at both ends: a reference for timing the sweeps without solving the TPBVP."""
    t = np.linspace(0.0, tf, n)
    blend = 0.5 - 0.5 * np.cos(np.pi * t / tf)
    rate = np.gradient(blend, t)
    ref = np.zeros((t.size, _core.STATE_DIM))
    ref[:, POSITION] = np.outer(blend, s["target"]["position"])
    ref[:, EULER.start] = np.pi * blend
    ref[:, VELOCITY] = np.outer(rate, s["target"]["position"])
    ref[:, RATES.start] = np.pi * rate
    return _core.ReferenceTrajectory(times=t, states=ref)


def bench_figures(*, steps: int, repeats: int) -> list[dict[str, Any]]:
    """The rows of ``vpflip bench``: name, median and spread [us or ms], what was timed."""
    if steps < 100:
        raise ValueError(f"--steps must be >= 100, got {steps}")
    if repeats < 1:
        raise ValueError(f"--repeats must be >= 1, got {repeats}")
    rows: list[dict[str, Any]] = []
    for label, ctrl in (("geometric control step", _core.RegulationController.GEOMETRIC),
                        ("GPGV control step", _core.RegulationController.GPGV)):
        st = _core.control_step_latency(controller=ctrl, steps=steps, warmup=min(1000, steps))
        rows.append({"name": label, "unit": "us", "median": st["p50_us"], "p99": st["p99_us"],
                     "p999": st["p999_us"], "max": st["max_us"],
                     "note": f"{st['steps']} steps of control + blade allocation"})
    s = load_scenario("tracking")
    cfg = build(s)
    reference = smooth_flip_reference(s)
    sweeps = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        _core.SddreTracker(params=cfg.params, reference=reference, config=cfg.tracker)
        sweeps.append(time.perf_counter() - t0)
    rows.append({"name": "both backward sweeps (3 s)", "unit": "ms", "median": 1e3 * statistics.median(sweeps),
                 "min": 1e3 * min(sweeps), "note": f"CVODES BDF, {repeats} repeats"})
    s6 = load_scenario("regulation-geometric")
    loops, calls = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = simulate(s6)
        calls.append(time.perf_counter() - t0)
        loops.append(r.metrics["wall_time_s"])
    rows.append({"name": "6 s regulation run, C++ loop", "unit": "ms", "median": 1e3 * statistics.median(loops),
                 "min": 1e3 * min(loops), "note": f"{r.metrics['steps']} steps, {repeats} repeats"})
    rows.append({"name": "6 s regulation run, simulate()", "unit": "ms", "median": 1e3 * statistics.median(calls),
                 "min": 1e3 * min(calls), "note": "the Python call, metrics included"})
    return rows
