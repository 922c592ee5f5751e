"""One call per run: a scenario in, the typed log and metrics.json's dict out."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from vpflip import _core
from vpflip.core_config import (allocator_options, build, params_from_scenario, regulation_config,
                                sim_config, tracker_config)
from vpflip.hover_loop import check_before_run
from vpflip.log import Log
from vpflip.metrics import run_metrics
from vpflip.results import RunResult
from vpflip.scenario import Scenario, load_scenario

__all__ = ["RunResult", "allocator_options", "flip_trajectory_for", "params_from_scenario",
           "regulation_config", "sim_config", "simulate", "simulate_tracking", "tracker_config"]


def _scenario(scenario: Scenario | str | Path) -> Scenario:
    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def _result(s: Scenario, raw: dict[str, Any]) -> RunResult:
    """RunResult from run_regulation()/run_tracking()'s dict."""
    log = Log(raw["log"]) if raw["log"] is not None else None
    metrics = run_metrics(s, raw["metrics"], ok=raw["ok"], message=raw["message"],
                          wall_time_s=raw["wall_time_s"])
    return RunResult(scenario=s, log=log, metrics=metrics, ok=bool(raw["ok"]), message=raw["message"])


def flip_trajectory_for(s: Scenario):
    """The TPBVP reference (section 4) a tracking scenario asks for."""
    from vpflip.tpbvp import solve_flip_trajectory

    tr, sim = s["trajectory"], s["simulation"]
    return solve_flip_trajectory(
        tf=tr["tf"], start_position=sim["initial_position"], start_euler=tr["start_euler"],
        end_position=s["target"]["position"], end_euler=tr["end_euler"],
        flip_angle=tr["flip_angle"], flip_axis=tr["flip_axis"], Q=np.diag(tr["Q"]),
        R=np.diag(tr["R"]), running_cost=tr["running_cost"], params=params_from_scenario(s),
        tol=tr["tol"])


def simulate_tracking(scenario: Scenario | str | Path, times: np.ndarray, states: np.ndarray, *,
                      reference_info: dict[str, Any] | None = None, record_log: bool = True) -> RunResult:
    """SDDRE tracking (section 5) of a reference given as arrays: times (N,), states (N, 12).

    The backward sweeps run along the reference, then the forward loop with allocation and
    saturation. The scenario supplies the vehicle, weights, allocation and step size.
    """
    s = _scenario(scenario)
    cfg = build(s)
    times = np.asarray(times, dtype=float)
    states = np.asarray(states, dtype=float)
    ref = _core.ReferenceTrajectory(times=times, states=states)
    t0 = time.perf_counter()
    tracker = _core.SddreTracker(params=cfg.params, reference=ref, config=cfg.tracker)
    sweep_s = time.perf_counter() - t0
    sim = cfg.sim
    sim.x0 = states[0]
    sim.R0 = _core.so3.from_euler_zyx(*states[0, _core.StateIndex.PHI:_core.StateIndex.PSI + 1])
    sim.t_final = min(sim.t_final, float(times[-1] - times[0]))
    sim.record_log = record_log
    raw = _core.run_tracking(params=cfg.params, tracker=tracker, allocator_options=cfg.allocator,
                             sim_config=sim)
    result = _result(s, raw)
    result.metrics["sweep_time_s"] = sweep_s
    if reference_info:
        result.metrics["reference"] = reference_info
    return result


def simulate(scenario: Scenario | str | Path, *, out: str | Path | None = None,
             force: bool = False, figures: bool = True, record_log: bool = True) -> RunResult:
    """Run a scenario in one call (for tracking: the TPBVP, both sweeps and the forward run).
    With `out`, also write its files there (vpflip.output.save_run). ``record_log=False``
    keeps the metrics only (RunResult.log is None), for many runs.

    Raises ValueError (ScenarioError) for bad input before anything runs; a run that fails
    (diverged, solver failure) returns ok=False with the reason in `message`.
    """
    s = _scenario(scenario)
    if s["scenario"]["kind"] == "tracking":
        t0 = time.perf_counter()
        traj = flip_trajectory_for(s)
        tpbvp_s = time.perf_counter() - t0
        dt = s["simulation"]["dt"]
        n = int(round(s["trajectory"]["tf"] / dt))
        times = np.linspace(0.0, s["trajectory"]["tf"], n + 1)
        result = simulate_tracking(s, times, traj.states(times), record_log=record_log,
                                   reference_info={"source": "tpbvp", "cost": float(traj.cost),
                                                   "solve_time_s": tpbvp_s})
        result.trajectory = traj
    else:
        cfg = build(s)
        check_before_run(s, cfg.params)  # the sampled hover loop and the flip's settling time
        cfg.sim.record_log = record_log
        controller = _core.RegulationController.__members__[s["scenario"]["controller"].upper()]
        raw = _core.run_regulation(params=cfg.params, controller=controller, control_config=cfg.regulation,
                                   allocator_options=cfg.allocator, sim_config=cfg.sim, lee=cfg.lee)
        result = _result(s, raw)
    if out is not None:
        from vpflip.output import save_run  # output -> figures -> matplotlib: only when asked

        save_run(result, out, force=force, figures=figures)
    return result
