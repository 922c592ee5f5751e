"""The vehicle as it flies, studied (``vpflip reproduce --effects``): the blade-servo lag swept
for the paper's three runs, the lag at which each first fails, a retuning at 35 ms, and one run
with every effect on. Writes ``effects/`` (effects.json, figures, the all-effects run) and a
section of the reproduction report."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from vpflip._io import atomic_write_text, prepare_out_dir
from vpflip.metrics import jsonable
from vpflip.scenario import Scenario, load_scenario
from vpflip.simulation import flip_trajectory_for, simulate, simulate_tracking

__all__ = ["ALL_EFFECTS", "RETUNE_GRID", "SERVO_TIME_CONSTANTS", "EffectsStudy", "run_effects_study", "section"]

#: The blade-servo time constants of the sweep [s].
SERVO_TIME_CONSTANTS = (0.0, 0.005, 0.010, 0.020, 0.035, 0.050, 0.070)
#: A full blade reversal of MIT ACL's variable-pitch prototype [s] (+max to -max pitch).
FULL_REVERSAL_S = 0.07
#: The retuning tried at 35 ms, for each run that fails there: factors on its R and Q weights
#: (regulation: R_o, Q_o; tracking: R_t and R_o, Q_t and Q_o) and the flip's duration [s]
#: (regulation: t2 - t1; tracking: the TPBVP's tf).
RETUNE_R = (1.0, 10.0, 100.0)
RETUNE_Q = (1.0, 0.1, 0.01)
RETUNE_DURATION = {"regulation": (1.0, 1.5, 2.5), "tracking": (3.0, 4.0, 5.0)}
RETUNE_GRID = tuple((r, q) for r in RETUNE_R for q in RETUNE_Q)
#: Every effect on at once (the one run with figures): a 20 ms servo lag rate-limited to the
#: prototype's reversal rate, +10 % mass and inertia, a 2 m/s wind with light turbulence and a
#: gust, sensor noise, a one-period computation delay, and rotor 3 losing 10 % thrust at 4 s.
ALL_EFFECTS: dict[str, Any] = {
    "actuator.time_constant": 0.02, "actuator.rate_limit": 15.0,
    "mismatch.mass": 1.1, "mismatch.inertia": [1.1, 1.1, 1.1],
    "wind.mean": [2.0, 0.0, 0.0], "wind.turbulence": "light", "wind.gusts": [[3.0, 0.5, 0.0, 1.5, 0.0]],
    "sensing.position_sigma": 0.005, "sensing.velocity_sigma": 0.01, "sensing.attitude_sigma": 0.002,
    "sensing.rate_sigma": 0.005, "sensing.delay_steps": 1,
    "faults.rotor": 3, "faults.t_start": 4.0, "faults.thrust_loss": 0.1,
}
RUNS = ("regulation-geometric", "regulation-gpgv", "tracking")


@dataclass
class EffectsStudy:
    sweep: list[dict[str, Any]]                 #: one row per (run, time constant)
    first_failure: dict[str, Optional[float]]   #: run -> the smallest failing time constant [s]
    retune: list[dict[str, Any]]                #: the retuning tries at 35 ms
    all_effects: Any                            #: the RunResult with every effect on
    files: dict[str, Path] = field(default_factory=dict)


def _row(run: str, tau: float, m: dict[str, Any]) -> dict[str, Any]:
    return {"run": run, "time_constant_s": tau, "final_position_error_m": m["final_position_error_m"],
            "maneuver_ok": m["maneuver_ok"], "flip_completed": m["flip_completed"], "settled": m["settled"],
            "peak_blade_rate_rad_s": m["peak_blade_rate_rad_s"], "blade_saturation_fraction": m["blade_saturation_fraction"],
            "min_altitude_m": m["min_altitude_m"]}


def _tracking_runner(s: Scenario) -> Callable[[Scenario], Any]:
    """simulate() for tracking scenarios with the TPBVP solved once."""
    traj = flip_trajectory_for(s)
    n = int(round(s["trajectory"]["tf"] / s["simulation"]["dt"]))
    times = np.linspace(0.0, s["trajectory"]["tf"], n + 1)
    states = traj.states(times)
    return lambda sc: simulate_tracking(sc, times, states, record_log=False)


def servo_sweep(time_constants=SERVO_TIME_CONSTANTS, progress: Optional[Callable[[int, int], None]] = None):
    rows = []
    total, done = len(RUNS) * len(time_constants), 0
    for run in RUNS:
        s = load_scenario(run)
        fly = _tracking_runner(s) if s["scenario"]["kind"] == "tracking" else (lambda sc: simulate(sc, record_log=False))
        for tau in time_constants:
            r = fly(s.with_overrides(**{"actuator.time_constant": tau}))
            rows.append(_row(run, tau, r.metrics) | {"ok": r.ok, "failure": r.message or None})
            done += 1
            if progress:
                progress(done, total)
    first = {run: next((r["time_constant_s"] for r in rows if r["run"] == run and not r["maneuver_ok"]), None)
             for run in RUNS}
    return rows, first


def _retuned(s: Scenario, r_f: float, q_f: float, duration: float) -> Scenario:
    if s["scenario"]["kind"] == "tracking":
        tk = s["tracking"]
        return s.with_overrides(**{"tracking.R_t": tk["R_t"] * r_f, "tracking.R_o": tk["R_o"] * r_f,
                                   "tracking.Q_t": tk["Q_t"] * q_f, "tracking.Q_o": tk["Q_o"] * q_f,
                                   "trajectory.tf": duration, "simulation.t_final": duration})
    w, f = s["weights"], s["flip"]
    return s.with_overrides(**{"weights.R_o": [v * r_f for v in w["R_o"]],
                               "weights.Q_o": [v * q_f for v in w["Q_o"]], "flip.t2": f["t1"] + duration})


def retune(failing: list[str], tau: float = 0.035) -> list[dict[str, Any]]:
    """Each run in `failing` at the servo lag tau [s], over RETUNE_GRID x its flip durations."""
    rows = []
    for run in failing:
        base = load_scenario(run).with_overrides(**{"actuator.time_constant": tau})
        kind = base["scenario"]["kind"]
        for duration in RETUNE_DURATION[kind]:
            fly = None
            for r_f, q_f in RETUNE_GRID:
                s = _retuned(base, r_f, q_f, duration)
                if kind == "tracking" and fly is None:
                    fly = _tracking_runner(s)  # one TPBVP per duration
                r = fly(s) if kind == "tracking" else simulate(s, record_log=False)
                m = r.metrics
                rows.append({"run": run, "R_factor": r_f, "Q_factor": q_f, "flip_duration_s": duration,
                             "maneuver_ok": m["maneuver_ok"], "final_position_error_m": m["final_position_error_m"],
                             "final_attitude_error_rad": m["final_attitude_error_rad"]})
    return rows


def _sweep_figure(rows: list[dict[str, Any]], path: Path) -> Path:
    from vpflip.figures import _plt, _save

    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for k, run in enumerate(RUNS):
        rr = [r for r in rows if r["run"] == run]
        tau = np.array([r["time_constant_s"] for r in rr]) * 1e3
        err = np.array([r["final_position_error_m"] or np.nan for r in rr])
        ax.semilogy(tau, err, "-", color=f"C{k}", label=run)
        bad = np.array([not r["maneuver_ok"] for r in rr])
        ax.semilogy(tau[bad], err[bad], "x", color=f"C{k}", ms=9)
    ax.axvline(FULL_REVERSAL_S / 4 * 1e3, color="0.5", ls=":", lw=0.8)
    ax.text(FULL_REVERSAL_S / 4 * 1e3, ax.get_ylim()[1], " 0.07 s reversal / 4", va="top", fontsize=7, color="0.4")
    ax.set_xlabel("blade-servo time constant [ms]")
    ax.set_ylabel("final position error [m]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("servo lag: final error; x = maneuver not ok")
    return _save(fig, path)


def _effects_figure(run: Any, path: Path) -> Path:
    from vpflip.figures import _plt, _save

    plt = _plt()
    log = run.log
    t = log["t"]
    fig, axes = plt.subplots(3, 1, figsize=(7, 7), sharex=True)
    for i in range(4):
        axes[0].plot(t, log["alpha"][:, i], color=f"C{i}", lw=0.6, alpha=0.6)
        axes[0].plot(t, log["alpha_actual"][:, i], color=f"C{i}", lw=1.0, label=f"rotor {i + 1}")
    axes[0].set_ylabel("blade angle [rad]\n(thin: commanded)")
    axes[0].legend(fontsize=7, ncol=4)
    for i, lab in enumerate(("x", "y", "z")):
        axes[1].plot(t, log.position[:, i], color=f"C{i}", label=lab)
        axes[1].plot(t, log["x_measured"][:, i], color=f"C{i}", lw=0.4, alpha=0.5)
    axes[1].set_ylabel("position [m]\n(thin: measured)")
    axes[1].legend(fontsize=7)
    for i, lab in enumerate(("wind x", "wind y", "wind z")):
        axes[2].plot(t, log["wind"][:, i], color=f"C{i}", label=lab)
    axes[2].set_ylabel("wind [m/s]")
    axes[2].set_xlabel("t [s]")
    axes[2].legend(fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].set_title("every effect on: servos, mismatch, wind, noise, delay, a rotor fault")
    return _save(fig, path)


def run_effects_study(out: Path, *, force: bool = False, progress=None) -> EffectsStudy:
    """The whole study into `out` (refused when not empty unless force)."""
    d = prepare_out_dir(out, force=force)
    rows, first = servo_sweep(progress=progress)
    failing = [r["run"] for r in rows if r["time_constant_s"] == 0.035 and not r["maneuver_ok"]]
    tries = retune(failing)
    from vpflip.output import save_run

    full = simulate(load_scenario("regulation-geometric").with_overrides(**ALL_EFFECTS))
    save_run(full, d / "all-effects", force=force)
    files = {"sweep_figure": _sweep_figure(rows, d / "servo_sweep.png"),
             "effects_figure": _effects_figure(full, d / "all_effects.png")}
    study = EffectsStudy(sweep=rows, first_failure=first, retune=tries, all_effects=full, files=files)
    atomic_write_text(d / "effects.json", json.dumps(jsonable(
        {"servo_sweep": rows, "first_failure_time_constant_s": first, "retune_at_35ms": tries,
         "all_effects": {"overrides": ALL_EFFECTS, "metrics": {k: v for k, v in full.metrics.items()
                                                              if k not in ("scenario", "readings")}}}),
        indent=2) + "\n")
    files["effects.json"] = d / "effects.json"
    return study


def _mm(v: Optional[float]) -> str:
    return "n/a" if v is None or not math.isfinite(v) else f"{v * 1e3:.1f} mm"


def section(doc: Any, study: EffectsStudy, rel: str) -> None:
    """The report's "effects" section (doc: the report's document builder; rel: the folder of
    the study relative to the report)."""
    doc.h(2, "The vehicle as it flies: blade-servo lag and every effect")
    doc.p("The paper's blades are where the allocator asks, at once: its ideal runs need blade rates of "
          "hundreds of rad/s (peak_blade_rate below at 0 ms). Here each rotor's blade follows a first-order "
          f"lag instead. For scale: MIT ACL's prototype reverses its blades in about {FULL_REVERSAL_S} s; a "
          f"first-order lag settles a reversal to 2 % in 4 time constants, so that servo is one of about "
          f"{FULL_REVERSAL_S / 4 * 1e3:.0f} ms.")
    rows = [[r["run"], f"{r['time_constant_s'] * 1e3:.0f}", _mm(r["final_position_error_m"]),
             "ok" if r["maneuver_ok"] else ("NOT ok" + ("" if r["flip_completed"] else ": no flip")),
             f"{r['peak_blade_rate_rad_s']:.1f}", f"{r['blade_saturation_fraction'] * 100:.1f} %"] for r in study.sweep]
    doc.table(["run", "time constant [ms]", "final error", "maneuver", "peak blade rate [rad/s]", "saturated steps"], rows)
    doc.p("First failing time constant: " + "; ".join(
        f"`{run}` {('%.0f ms' % (t * 1e3)) if t is not None else 'none up to 70 ms'}"
        for run, t in study.first_failure.items()) + ".")
    doc.images([(f"{rel}/servo_sweep.png", "final position error against the servo lag")])
    ok = [t for t in study.retune if t["maneuver_ok"]]
    failing = sorted({t["run"] for t in study.retune})
    doc.p(("Retuning at 35 ms, for the runs that fail there (" + ", ".join(f"`{r}`" for r in failing) + "): "
           f"{len(study.retune)} tries of the R weights x{', x'.join(f'{r:g}' for r in RETUNE_R)}, the Q weights "
           f"x{', x'.join(f'{q:g}' for q in RETUNE_Q)} and the flip's duration; {len(ok)} recover the maneuver"
           + (": " + "; ".join(f"`{t['run']}` R x{t['R_factor']:g}, Q x{t['Q_factor']:g}, "
                               f"{t['flip_duration_s']:g} s ({_mm(t['final_position_error_m'])})" for t in ok[:8])
              if ok else "") + ".") if failing else "Every run still completes its maneuver at 35 ms: no retuning needed.")
    m = study.all_effects.metrics
    doc.p("Every effect at once (geometric SDRE): " + ", ".join(f"`{k} = {v}`" for k, v in ALL_EFFECTS.items())
          + f". Maneuver {'ok' if m['maneuver_ok'] else 'NOT ok'}; final error {_mm(m['final_position_error_m'])}, "
          f"lowest z {m['min_altitude_m']:.3f} m, peak blade rate {m['peak_blade_rate_rad_s']:.1f} rad/s.")
    doc.images([(f"{rel}/all_effects.png", "commanded and actual blades, true and measured position, the wind")])
