"""One call per run: a scenario in, the log as arrays and the metrics of metrics.json out."""

from __future__ import annotations

import csv
import io
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from vpflip import _core
from vpflip._io import atomic_write_text, prepare_out_dir
from vpflip.scenario import Scenario, load_scenario

#: Readings that are not options: the paper leaves one sensible reading (docs/readings.md).
FIXED_READINGS: dict[str, str] = {
    "eq7_first_block": "xi1dot (eq. 7 prints xi1)",
    "eq12_pitch_row": "tau_theta = K L (-C_T1 + C_T3) from eq. 10 (eq. 12 lacks the row)",
    "blade_formula_K": "eq. 20 then eq. 21 (the discretised formula's extra K belongs to A of eq. 13)",
    "ct_prev": "C_T rebuilt from the saturated blades; the first step starts from hover",
}
#: Fixed readings of the regulation controllers only (section 3).
FIXED_REGULATION_READINGS: dict[str, str] = {
    "omega_d": "0 (Omega_d is not defined for regulation)",
    "eq30_at_t2": "the last branch (t >= t2)",
    "phi_des_clip": "arcsin argument clipped to [-1, 1]",
}
#: Regulation-only reading options of the [readings] table.
_REGULATION_READING_KEYS = ("q_t", "thrust_projection", "theta_des", "e_R_floor")


def _enum(enum_type: Any, name: str) -> Any:
    return getattr(enum_type, name.upper())


def params_from_scenario(s: Scenario) -> _core.QuadrotorParams:
    """QuadrotorParams of the scenario's [vehicle] table, validated by the core."""
    v = dict(s["vehicle"])
    reading = v.pop("k_lift_reading")
    p = _core.QuadrotorParams.paper(_enum(_core.KLiftReading, reading))
    for key, value in v.items():
        setattr(p, key, value)
    p.validate()
    return p


def regulation_config(s: Scenario) -> _core.RegulationConfig:
    """The core's RegulationConfig for a regulation scenario."""
    w, r, f, tgt = s["weights"], s["readings"], s["flip"], s["target"]
    c = _core.RegulationConfig()
    c.Q_t = np.diag(s.resolved_q_t())
    c.R_t = np.diag(w["R_t"])
    c.Q_o = np.diag(w["Q_o"])
    c.R_o = np.diag(w["R_o"])
    c.translation_drag = _enum(_core.TranslationDragReading, r["translation_drag"])
    c.translation_input = _enum(_core.TranslationInputReading, r["translation_input"])
    c.thrust_projection = _enum(_core.ThrustProjectionReading, r["thrust_projection"])
    c.theta_des = _enum(_core.ThetaDesReading, r["theta_des"])
    c.e_R_floor = r["e_R_floor"]
    c.psi_des = tgt["psi_des"]
    c.target_position = tgt["position"]
    c.target_velocity = tgt["velocity"]
    c.flip_enabled = f["enabled"]
    c.flip_value = f["value"]
    c.t1 = f["t1"]
    c.t2 = f["t2"]
    c.flip_axis = _enum(_core.FlipAxis, f["axis"])
    return c


def allocator_options(s: Scenario) -> _core.AllocatorOptions:
    a = s["allocation"]
    o = _core.AllocatorOptions()
    o.yaw_law = _enum(_core.YawLaw, a["yaw_law"])
    o.mode = _enum(_core.AllocationMode, a["mode"])
    o.yaw_weight = a["w_yaw"]
    return o


def sim_config(s: Scenario) -> _core.SimConfig:
    sim = s["simulation"]
    c = _core.SimConfig()
    c.dt = sim["dt"]
    c.t_final = sim["t_final"]
    c.plant = _enum(_core.PlantModel, sim["plant"])
    c.attitude_integrator = _enum(_core.AttitudeIntegrator, sim["attitude_integrator"])
    x0 = np.zeros(_core.STATE_DIM)
    x0[0:3] = sim["initial_position"]
    x0[3:6] = sim["initial_euler"]
    c.x0 = x0
    c.R0 = _core.so3.from_euler_zyx(*sim["initial_euler"])
    return c


def readings_used(s: Scenario) -> dict[str, Any]:
    """Every reading the run used, by name (docs/readings.md)."""
    regulation = s["scenario"]["kind"] == "regulation"
    r = {k: v for k, v in s["readings"].items() if regulation or k not in _REGULATION_READING_KEYS}
    if regulation and s["scenario"]["controller"] != "geometric":
        r.pop("e_R_floor", None)  # e_R exists only in the geometric controller
    if regulation:
        r["q_t"] = {"reading": r["q_t"], "Q_t_diagonal": s.resolved_q_t(),
                    "explicit": s["weights"]["Q_t"] is not None}
        r.update(FIXED_REGULATION_READINGS)
    r["k_lift"] = s["vehicle"]["k_lift_reading"]
    r["yaw_law"] = s["allocation"]["yaw_law"]
    r["allocation_mode"] = s["allocation"]["mode"]
    r.update(FIXED_READINGS)
    return r


@dataclass
class RunResult:
    """A finished run: the log as arrays, metrics (metrics.json) and whether it succeeded."""

    scenario: Scenario
    log: dict[str, np.ndarray]
    metrics: dict[str, Any]
    ok: bool
    message: str = ""
    figures: list[Path] = field(default_factory=list)
    trajectory: Any = None  # the TPBVP reference of a tracking run

    @property
    def t(self) -> np.ndarray:
        return self.log["t"]

    @property
    def states(self) -> np.ndarray:
        """(N + 1, 12) states in eq. 5 order."""
        return self.log["x"]

    def csv_text(self) -> str:
        return trajectory_csv(self.log, so3=self.metrics.get("so3_plant", False))

    def save(self, out: str | Path, *, force: bool = False, figures: bool = True,
             progress: Callable[[int, int], None] | None = None) -> Path:
        """Write trajectory.csv, figures/*.png and, last, metrics.json into `out` (refuses a
        non-empty folder unless force=True). Each file is written under a temporary name and
        renamed, so an interrupted save leaves no half-written file. ``progress(done, total)``
        is called after each file."""
        d = prepare_out_dir(out, force=force)
        n_figs = 0
        if figures:
            from vpflip import figures as figs

            n_figs = figs.TRACKING_FIGURE_COUNT if "reference" in self.log else figs.REGULATION_FIGURE_COUNT
        total = n_figs + 2
        atomic_write_text(d / "trajectory.csv", self.csv_text())
        if progress is not None:
            progress(1, total)
        if figures:
            step = (lambda k, _n: progress(1 + k, total)) if progress is not None else None
            self.figures = (figs.tracking_figures(self, d / "figures", progress=step)
                            if "reference" in self.log else
                            figs.regulation_figures(self, d / "figures", progress=step))
        atomic_write_text(d / "metrics.json", json.dumps(_jsonable(self.metrics), indent=2) + "\n")
        if progress is not None:
            progress(total, total)
        return d


def _jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist())
    if isinstance(v, (np.floating, float)):
        f = float(v)
        return f if math.isfinite(f) else None
    if isinstance(v, (np.integer,)):
        return int(v)
    return v


def blade_sign_change_time(t: np.ndarray, alpha: np.ndarray) -> float | None:
    """Last time the mean blade angle goes from + to - (None if it never does) [s]."""
    mean = alpha.mean(axis=1)
    idx = np.nonzero((mean[:-1] > 0) & (mean[1:] <= 0))[0]
    if idx.size == 0:
        return None
    i = idx[-1]
    # linear interpolation of the zero crossing
    m0, m1 = mean[i], mean[i + 1]
    return float(t[i] + (t[i + 1] - t[i]) * m0 / (m0 - m1)) if m0 != m1 else float(t[i])


def compute_metrics(s: Scenario, log: dict[str, np.ndarray], *, wall_time_s: float,
                    so3_plant: bool) -> dict[str, Any]:
    x = log["x"]
    target = np.asarray(s["target"]["position"])
    n = x.shape[0]
    R_last = log["R"][-1].reshape(3, 3)
    applied = log["wrench_applied"]
    m: dict[str, Any] = {
        "final_position_error_m": float(np.linalg.norm(x[-1, 0:3] - target)),
        "final_position_m": x[-1, 0:3].tolist(),
        "final_euler_rad": x[-1, 3:6].tolist(),
        "max_abs_det_R_minus_1": float(np.max(np.abs(log["det_R"] - 1.0))),
        "max_orthogonality_error": float(np.max(log["orthogonality"])),
        "blade_saturation_fraction": float(np.mean(log["saturated"].any(axis=1))),
        "peak_thrust_N": float(applied[:, 0].max()),
        "min_thrust_N": float(applied[:, 0].min()),
        "peak_torque_Nm": np.abs(applied[:, 1:4]).max(axis=0).tolist(),
        "blade_sign_change_time_s": blade_sign_change_time(log["t"], log["alpha"]),
        "riccati_failed_steps": int(np.count_nonzero(log["care_status"])),
        "dt_s": float(s["simulation"]["dt"]),
        "steps": int(n - 1),
        "wall_time_s": float(wall_time_s),
        "so3_plant": so3_plant,
    }
    if so3_plant:
        m["final_euler_from_R_rad"] = _core.so3.to_euler_zyx(_core.so3.project(R_last)).tolist()
    if s["scenario"]["kind"] == "regulation" and s["scenario"]["controller"] == "geometric":
        m["final_psi"] = float(log["psi"][-1])
    m["readings"] = readings_used(s)
    m["scenario"] = s.data
    return m


def trajectory_csv(log: dict[str, np.ndarray], *, so3: bool) -> str:
    """trajectory.csv: a header row, then one row per step (../DESIGN.md columns)."""
    cols: list[tuple[str, np.ndarray]] = [("t", log["t"])]
    cols += [(n, log["x"][:, i]) for i, n in enumerate(_core.STATE_NAMES)]
    cols += [(f"{n}_cmd", log["wrench_cmd"][:, i]) for i, n in enumerate(_core.WRENCH_NAMES)]
    cols += [(n, log["wrench_applied"][:, i]) for i, n in enumerate(_core.WRENCH_NAMES)]
    cols += [(f"alpha{i + 1}", log["alpha"][:, i]) for i in range(4)]
    cols += [(f"ct{i + 1}", log["ct"][:, i]) for i in range(4)]
    if so3:
        cols += [(f"R{i + 1}{j + 1}", log["R"][:, 3 * i + j]) for i in range(3) for j in range(3)]
    cols += [(f"sat{i + 1}", log["saturated"][:, i]) for i in range(4)]
    cols += [(f"{n}_des", log["euler_des"][:, i]) for i, n in enumerate(("phi", "theta", "psi"))]
    cols += [("psi_error", log["psi"]), ("det_R", log["det_R"]), ("care_status", log["care_status"])]
    if "reference" in log:
        cols += [(f"{n}_ref", log["reference"][:, i]) for i, n in enumerate(_core.STATE_NAMES[:6])]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([c[0] for c in cols])
    data = np.column_stack([c[1].astype(float) for c in cols])
    for row in data:
        w.writerow([f"{v:.10g}" for v in row])
    return buf.getvalue()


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


def tracker_config(s: Scenario) -> _core.SddreTrackerConfig:
    tk, r = s["tracking"], s["readings"]
    I3 = np.eye(3)
    c = _core.SddreTrackerConfig()
    c.translation_weights = _core.TrackingWeights(Q=tk["Q_t"] * I3, R=tk["R_t"] * I3, F=tk["F_t"] * I3)
    c.attitude_weights = _core.TrackingWeights(Q=tk["Q_o"] * I3, R=tk["R_o"] * I3, F=tk["F_o"] * I3)
    sweep = c.sweep
    sweep.method = _enum(_core.DreMethod, tk["sweep"])
    c.sweep = sweep
    c.drag = _enum(_core.TranslationDragReading, r["translation_drag"])
    c.input = _enum(_core.TranslationInputReading, r["translation_input"])
    c.attitude_input_matrix = _enum(_core.AttitudeInputMatrixReading, tk["attitude_input_matrix"])
    return c


def simulate_tracking(scenario: Scenario | str | Path, times: np.ndarray, states: np.ndarray, *,
                      reference_info: dict[str, Any] | None = None) -> RunResult:
    """SDDRE tracking (section 5) of a reference given as arrays: times (N,), states (N, 12).

    The backward sweeps run along the reference, then the forward loop with allocation and
    saturation. The scenario supplies the vehicle, weights, allocation and step size.
    """
    s = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    params = params_from_scenario(s)
    times = np.asarray(times, dtype=float)
    states = np.asarray(states, dtype=float)
    ref = _core.ReferenceTrajectory(times=times, states=states)
    t0 = time.perf_counter()
    tracker = _core.SddreTracker(params=params, reference=ref, config=tracker_config(s))
    sweep_s = time.perf_counter() - t0
    cfg = sim_config(s)
    x0 = states[0].copy()
    cfg.x0 = x0
    cfg.R0 = _core.so3.from_euler_zyx(*x0[3:6])
    cfg.t_final = min(cfg.t_final, float(times[-1] - times[0]))
    raw = _core.run_tracking(params=params, tracker=tracker, allocator_options=allocator_options(s),
                             sim_config=cfg)
    result = _result_from_raw(s, raw, so3_plant=s["simulation"]["plant"] != "euler")
    m = result.metrics
    err = np.linalg.norm(result.log["x"][:, 0:3] - result.log["reference"][:, 0:3], axis=1)
    m["tracking_error_initial_m"] = float(err[0])
    m["tracking_error_final_m"] = float(err[-1])
    m["tracking_error_max_m"] = float(err.max())
    m["sweep_time_s"] = sweep_s
    m["readings"].update({
        "sddre_attitude_input_matrix": s["tracking"]["attitude_input_matrix"],
        "sddre_sweep_along_reference": "A(x), B(x) of eqs. 48-49 evaluated on the reference",
        "tpbvp_running_cost": s["trajectory"]["running_cost"],
        "tpbvp_control_weight": {"R_diagonal": s["trajectory"]["R"]},
        "tpbvp_boundary_conditions": "states fixed at both ends, co-states free",
    })
    if reference_info:
        m["reference"] = reference_info
    return result


def _result_from_raw(s: Scenario, raw: dict[str, Any], *, so3_plant: bool) -> RunResult:
    steps_run = int(raw["steps_run"])
    log = {k: np.asarray(v)[:steps_run] for k, v in raw["log"].items()}
    metrics = compute_metrics(s, log, wall_time_s=float(raw["wall_time_s"]), so3_plant=so3_plant)
    metrics["ok"] = bool(raw["ok"])
    metrics["failure"] = raw["message"] or None
    return RunResult(scenario=s, log=log, metrics=metrics, ok=bool(raw["ok"]), message=raw["message"])


def simulate(scenario: Scenario | str | Path, *, out: str | Path | None = None,
             force: bool = False, figures: bool = True) -> RunResult:
    """Run a scenario in one call (for tracking: the TPBVP, both sweeps and the forward run).
    With `out`, also write its files there.

    Raises ValueError (ScenarioError) for bad input before anything runs; a run that fails
    (diverged, solver failure) returns ok=False with the reason in `message`.
    """
    s = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    kind = s["scenario"]["kind"]
    if kind == "tracking":
        t0 = time.perf_counter()
        traj = flip_trajectory_for(s)
        tpbvp_s = time.perf_counter() - t0
        dt = s["simulation"]["dt"]
        n = int(round(s["trajectory"]["tf"] / dt))
        times = np.linspace(0.0, s["trajectory"]["tf"], n + 1)
        result = simulate_tracking(s, times, traj.states(times),
                                   reference_info={"source": "tpbvp", "cost": float(traj.cost),
                                                   "solve_time_s": tpbvp_s})
        result.trajectory = traj
    else:
        params = params_from_scenario(s)
        controller = _enum(_core.RegulationController, s["scenario"]["controller"])
        raw = _core.run_regulation(params=params, controller=controller,
                                   control_config=regulation_config(s),
                                   allocator_options=allocator_options(s), sim_config=sim_config(s))
        result = _result_from_raw(s, raw, so3_plant=s["simulation"]["plant"] != "euler")
    if out is not None:
        result.save(out, force=force, figures=figures)
    return result
