#!/usr/bin/env python3
"""vpflip next to a fair NumPy/SciPy peer (bench/peer.py), timed side by side in one process.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python bench/compare.py [--quick] [--json FILE]

First the agreement checks (so the timings compare the same computation):
  - the peer's control step evaluated at vpflip's logged states of the regulation-geometric run
    (ct_prev = vpflip's logged C_T of the step before) against vpflip's logged commands;
  - the peer's own closed-loop run against vpflip's (max state difference, final position/Euler);
  - the peer's backward sweeps (solve_ivp) against vpflip.riccati_sweep;
  - the plain solve_bvp TPBVP against vpflip's cached solve.
Then a table of medians (and minima) over repeats, with the ratio peer / vpflip, for:
  - one geometric control step (control + allocation): the peer's step against vpflip's C++ step
    (``vpflip._core.control_step_latency`` when the module has it; otherwise, with a note, the C++
    loop time per step of a whole run, wall_time_s / steps, which also includes RK4 and logging);
  - the whole regulation run: the peer's loop against vpflip.simulate and against the C++ loop
    time (metrics["wall_time_s"]);
  - one backward sweep of eqs. 48-51 per subsystem (solve_ivp BDF against CVODES BDF, both at
    rtol = atol = 1e-8), along bench/compare_dre.py's flip reference;
  - the TPBVP of section 4: vpflip's cached solve against a plain solve_bvp with the finite
    difference Jacobian (bench/bench_tpbvp.py's plain_derivation / plain_solve);
  - the overhead of vpflip.simulate() (no out, so no figures) over the same run driven from C++:
    the loop's own wall_time_s and a direct _core.run_regulation call (target: within 10 %).
--quick: one or two repeats, a 2 s regulation run (through the flip) and a sparse step check (a smoke test, < ~60 s).
--json FILE: every figure, machine-readable, units in the key names.
Timings depend on the machine and its load; nothing here asserts them.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy: one BLAS thread (DESIGN.md)

import argparse  # noqa: E402
import importlib.util  # noqa: E402
import json  # noqa: E402
import math  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any, Callable  # noqa: E402

import numpy as np  # noqa: E402

import vpflip  # noqa: E402
from vpflip import _core  # noqa: E402
from vpflip.core_config import build as build_core_config  # noqa: E402

BENCH = Path(__file__).resolve().parent


def _load(name: str):
    """A module of bench/ by file name (bench/ is not a package)."""
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


peer = _load("peer")
SCENARIO = "regulation-geometric"
#: solve_ivp methods tried for the peer's sweep (BDF is CVODES's method; LSODA switches itself).
SWEEP_METHODS = ("BDF", "LSODA")


# --------------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------------

def timed(fn: Callable[[], Any], repeats: int) -> tuple[list[float], Any]:
    """Wall times [s] of `repeats` calls and the last result."""
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return times, out


def summary(times_s: list[float], unit: str) -> dict[str, float]:
    scale = {"s": 1.0, "ms": 1e3, "us": 1e6}[unit]
    return {f"median_{unit}": statistics.median(times_s) * scale, f"min_{unit}": min(times_s) * scale,
            "repeats": len(times_s)}


def hover_ct() -> np.ndarray:
    return np.asarray(vpflip.VariablePitchAllocator(vpflip.QuadrotorParams.paper()).hover_ct(),
                      dtype=float)


# --------------------------------------------------------------------------------------------
# agreement
# --------------------------------------------------------------------------------------------

def step_agreement(scenario, log: dict[str, np.ndarray], stride: int) -> dict[str, Any]:
    """The peer's step at vpflip's logged states (every `stride`-th row) against the log."""
    step = peer.GeometricStep(peer.setup_from_scenario(scenario))
    ct_hover = hover_ct()
    rows = np.arange(0, log["t"].size, stride)
    d_thrust = d_tau = d_tau_scaled = d_alpha = d_ct = d_applied = d_psi = 0.0
    tau_scale = float(np.max(np.linalg.norm(log["wrench_cmd"][:, 1:4], axis=1)))
    sat_mismatch = 0
    t0 = time.perf_counter()
    for k in rows:
        x = log["x"][k]
        R = log["R"][k].reshape(3, 3)
        ct_prev = log["ct"][k - 1] if k > 0 else ct_hover
        out = step.step(float(log["t"][k]), x, R, x[9:12], ct_prev)
        w_vp, w_pe = log["wrench_cmd"][k], out["wrench"]
        d_thrust = max(d_thrust, abs(w_pe[0] - w_vp[0]) / abs(w_vp[0]))
        dt_abs = float(np.linalg.norm(w_pe[1:4] - w_vp[1:4]))
        d_tau = max(d_tau, dt_abs / max(float(np.linalg.norm(w_vp[1:4])), 1e-12))
        d_tau_scaled = max(d_tau_scaled, dt_abs / tau_scale)
        d_alpha = max(d_alpha, float(np.max(np.abs(out["alpha"] - log["alpha"][k]))))
        d_ct = max(d_ct, float(np.max(np.abs(out["ct"] - log["ct"][k]))))
        d_applied = max(d_applied, float(np.max(np.abs(out["applied"] - log["wrench_applied"][k]))))
        d_psi = max(d_psi, abs(out["psi"] - float(log["psi"][k])))
        sat_mismatch += int(np.any(out["saturated"] != log["saturated"][k].astype(bool)))
    return {
        "steps_checked": int(rows.size),
        "stride": stride,
        "thrust_max_rel_diff": d_thrust,
        "torque_max_rel_diff": d_tau,
        "torque_max_diff_over_peak_torque": d_tau_scaled,
        "alpha_max_abs_diff_rad": d_alpha,
        "ct_max_abs_diff": d_ct,
        "applied_wrench_max_abs_diff_N_or_Nm": d_applied,
        "psi_max_abs_diff": d_psi,
        "saturation_flag_mismatch_steps": sat_mismatch,
        "peer_failed_care_solves": step.failed_solves,
        "check_time_s": time.perf_counter() - t0,
    }


def run_agreement(vp_log: dict[str, np.ndarray], pe_log: dict[str, np.ndarray]) -> dict[str, Any]:
    n = min(vp_log["t"].size, pe_log["t"].size)
    dx = np.abs(pe_log["x"][:n] - vp_log["x"][:n])
    dR = np.abs(pe_log["R"][:n] - vp_log["R"][:n])
    d_alpha = np.abs(pe_log["alpha"][:n] - vp_log["alpha"][:n])
    R_vp, R_pe = vp_log["R"][n - 1].reshape(3, 3), pe_log["R"][n - 1].reshape(3, 3)
    return {
        "rows_compared": int(n),
        "duration_s": float(vp_log["t"][n - 1]),
        "max_position_diff_m": float(dx[:, 0:3].max()),
        "max_euler_diff_rad": float(dx[:, 3:6].max()),
        "max_velocity_diff_m_per_s": float(dx[:, 6:9].max()),
        "max_euler_rate_diff_rad_per_s": float(dx[:, 9:12].max()),
        "max_R_entry_diff": float(dR.max()),
        "max_alpha_diff_rad": float(d_alpha.max()),
        "final_position_vpflip_m": vp_log["x"][n - 1, 0:3].tolist(),
        "final_position_peer_m": pe_log["x"][n - 1, 0:3].tolist(),
        "final_euler_vpflip_rad": vp_log["x"][n - 1, 3:6].tolist(),
        "final_euler_peer_rad": pe_log["x"][n - 1, 3:6].tolist(),
        "final_euler_from_R_vpflip_rad": peer.euler_from_R(R_vp).tolist(),
        "final_euler_from_R_peer_rad": peer.euler_from_R(R_pe).tolist(),
        "final_position_diff_m": float(np.linalg.norm(pe_log["x"][n - 1, 0:3] - vp_log["x"][n - 1, 0:3])),
        "final_euler_diff_rad": float(np.max(np.abs(pe_log["x"][n - 1, 3:6] - vp_log["x"][n - 1, 3:6]))),
    }


def sweep_agreement(vp_sched, sol, grid: np.ndarray) -> dict[str, float]:
    K_v, s_v = vp_sched.evaluate(grid)
    K_p, s_p = peer.sweep_gains(sol, grid)
    eK = np.max(np.linalg.norm(K_v - K_p, axis=(1, 2)) / np.linalg.norm(K_v, axis=(1, 2)))
    es = np.max(np.linalg.norm(s_v - s_p, axis=1)) / np.max(np.linalg.norm(s_v, axis=1))
    return {"K_max_rel_diff": float(eK), "s_max_rel_diff_over_peak": float(es)}


# --------------------------------------------------------------------------------------------
# the measurements
# --------------------------------------------------------------------------------------------

def vpflip_step_latency(steps: int, warmup: int) -> dict[str, Any]:
    fn = getattr(_core, "control_step_latency", None)
    if fn is not None:
        try:
            d = dict(fn(controller=vpflip.RegulationController.GEOMETRIC, steps=steps, warmup=warmup))
            d = {k: float(v) for k, v in d.items()}
            d["median_us"] = d["p50_us"]
            return {"source": "vpflip._core.control_step_latency (C++ step timed inside the closed-loop "
                              "flip, not paced)", **d}
        except TypeError as e:  # a different signature than expected: fall back, say why
            note = f"control_step_latency(controller=, steps=, warmup=) failed: {e}"
    else:
        note = "vpflip._core.control_step_latency is not available in this build"
    return {"source": "run_regulation wall_time_s / steps (includes RK4 and logging)", "note": note}


def measure(args: argparse.Namespace) -> dict[str, Any]:
    quick = args.quick
    rep_fast = 2 if quick else 15  # vpflip runs, cached TPBVP solves
    rep_slow = 1 if quick else 3  # peer runs, plain TPBVP solves
    rep_sweep = 2 if quick else 5
    t_run = 2.0 if quick else 6.0  # the flip must end inside the run (t2 = 2 s)
    out: dict[str, Any] = {
        "config": {"quick": quick, "scenario": SCENARIO, "run_duration_s": t_run,
                   "openblas_num_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
                   "python": platform.python_version(), "numpy": np.__version__,
                   "scipy": __import__("scipy").__version__, "vpflip": vpflip.__version__,
                   "machine": platform.machine(), "cpu_count": os.cpu_count(),
                   "load_average_1min": os.getloadavg()[0]},
        "agreement": {}, "timings": {},
    }
    ag, tm = out["agreement"], out["timings"]
    full = vpflip.load_scenario(SCENARIO)
    scen = full if not quick else full.with_overrides(**{"simulation.t_final": t_run})

    # ---- agreement of the step along vpflip's full run ----------------------------------------
    print("agreement checks ...", flush=True)
    vp_full = vpflip.simulate(full)
    if not vp_full.ok:
        raise RuntimeError(f"vpflip run failed: {vp_full.message}")
    ag["step"] = step_agreement(full, vp_full.log, stride=20 if quick else 1)

    # ---- the peer's closed-loop run (also the first timing of it) ----------------------------
    setup = peer.setup_from_scenario(scen)
    peer_run_times, pe_log = timed(lambda: peer.simulate_regulation(setup), rep_slow)
    vp_log = vp_full.log if not quick else vpflip.simulate(scen).log
    ag["run"] = run_agreement(vp_log, pe_log)
    ag["run"]["peer_failed_care_solves"] = int(pe_log["failed_solves"])

    # ---- sweeps ---------------------------------------------------------------------------
    compare_dre = _load("compare_dre")
    reference = compare_dre.flip_reference()
    times, states = np.asarray(reference.times), np.asarray(reference.states)
    params = vpflip.QuadrotorParams.paper()
    grid = np.linspace(reference.t_initial, reference.t_final, 601)
    subs = {"translation": (vpflip.DreSubsystem.TRANSLATION, vpflip.TrackingWeights.translation_paper(),
                            peer.TrackingWeights.translation_paper()),
            "attitude": (vpflip.DreSubsystem.ATTITUDE, vpflip.TrackingWeights.attitude_paper(),
                         peer.TrackingWeights.attitude_paper())}
    ag["sweep"], tm["sweep"] = {}, {}
    for name, (sub, w_vp, w_pe) in subs.items():
        vp_t, sched = timed(lambda sub=sub, w_vp=w_vp: vpflip.riccati_sweep(
            params=params, reference=reference, subsystem=sub, weights=w_vp), max(rep_sweep, 5 if quick else 20))
        tm["sweep"][name] = {"vpflip_cvodes_BDF": {**summary(vp_t, "ms"), "steps": int(sched.stats["steps"])}}
        ag["sweep"][name] = {}
        best = math.inf
        for method in SWEEP_METHODS:
            pe_t, sol = timed(lambda name=name, w_pe=w_pe, method=method: peer.riccati_sweep(
                times, states, name, w_pe, method=method), rep_sweep)
            ag["sweep"][name][method] = sweep_agreement(sched, sol, grid)
            tm["sweep"][name][f"peer_solve_ivp_{method}"] = {
                **summary(pe_t, "ms"), "steps": int(sol.t.size - 1), "nfev": int(sol.nfev),
                "ratio_peer_over_vpflip": statistics.median(pe_t) / statistics.median(vp_t)}
            if statistics.median(pe_t) < best:
                best = statistics.median(pe_t)
                tm["sweep"][name]["peer_best_method"] = method
        tm["sweep"][name]["ratio_peer_best_over_vpflip"] = best / statistics.median(vp_t)
        tm["sweep"][name]["_best_peer_median_ms"] = best * 1e3
    # the two sweeps a tracking run needs, together: each side's medians summed
    vp_both = sum(tm["sweep"][n]["vpflip_cvodes_BDF"]["median_ms"] for n in subs)
    pe_both = sum(tm["sweep"][n].pop("_best_peer_median_ms") for n in subs)
    tm["sweep_both"] = {"vpflip_cvodes_BDF_median_sum_ms": vp_both, "peer_best_median_sum_ms": pe_both,
                        "ratio_peer_best_over_vpflip": pe_both / vp_both}

    # ---- TPBVP -----------------------------------------------------------------------------
    print("TPBVP ...", flush=True)
    bench_tpbvp = _load("bench_tpbvp")
    problem = vpflip.FlipProblem()
    vpflip.solve_flip_trajectory()  # warm-up: derivation from the disk cache (or cold) into memory
    vp_tp, traj = timed(lambda: vpflip.solve_flip_trajectory(), rep_fast)
    der_t, fun = timed(lambda: bench_tpbvp.plain_derivation(problem), 1)
    mesh = np.linspace(0.0, problem.tf, 31)
    pl_t, sol_bvp = timed(lambda: bench_tpbvp.plain_solve(problem, fun, mesh, [1e-4]), rep_slow)
    tgrid = np.linspace(0.0, problem.tf, 301)
    x_vp = np.asarray(traj.states(tgrid))
    x_pl = sol_bvp.sol(tgrid)[:12].T
    ag["tpbvp"] = {"plain_status": int(sol_bvp.status), "plain_nodes": int(sol_bvp.x.size),
                   "vpflip_nodes": int(traj.stats.nodes),
                   "max_position_diff_m": float(np.abs(x_vp[:, 0:3] - x_pl[:, 0:3]).max()),
                   "max_euler_diff_rad": float(np.abs(x_vp[:, 3:6] - x_pl[:, 3:6]).max()),
                   "max_state_diff": float(np.abs(x_vp - x_pl).max())}
    tm["tpbvp"] = {"vpflip_cached_solve": summary(vp_tp, "s"),
                   "peer_plain_solve_bvp_fd_jacobian": summary(pl_t, "s"),
                   "peer_plain_derivation_lambdify": summary(der_t, "s"),
                   "ratio_peer_over_vpflip": statistics.median(pl_t) / statistics.median(vp_tp)}

    # ---- the control step -----------------------------------------------------------------
    print("control step ...", flush=True)
    n_step = 200 if quick else 3000
    step = peer.GeometricStep(peer.setup_from_scenario(full))
    log = vp_full.log
    rows = np.linspace(0, log["t"].size - 1, n_step).astype(int)
    ct_h = hover_ct()
    samples = [(float(log["t"][k]), log["x"][k].copy(), log["R"][k].reshape(3, 3).copy(),
                log["ct"][k - 1].copy() if k > 0 else ct_h) for k in rows]
    for t, x, R, c in samples[:20]:  # warm-up
        step.step(t, x, R, x[9:12], c)
    per_call = []
    for t, x, R, c in samples:
        t0 = time.perf_counter()
        step.step(t, x, R, x[9:12], c)
        per_call.append(time.perf_counter() - t0)
    pc = np.asarray(per_call) * 1e6
    peer_step = {"steps": len(per_call), "median_us": float(np.median(pc)), "p50_us": float(np.median(pc)),
                 "min_us": float(pc.min()),
                 "p99_us": float(np.percentile(pc, 99)), "mean_us": float(pc.mean()),
                 "max_us": float(pc.max())}
    # context: the share of SciPy's CARE (eq. 27) in the peer's step, on the same states
    care_t = []
    for t, x, R, c in samples[: min(len(samples), 1000)]:
        A_o, B_o = peer.attitude_sdc(step.p, x[3:6], x[9:12])
        t0 = time.perf_counter()
        peer.scipy.linalg.solve_continuous_are(A_o, B_o, step.Q_o, step.R_o)
        care_t.append(time.perf_counter() - t0)
    peer_step["care_only_median_us"] = statistics.median(care_t) * 1e6
    peer_step["care_only_min_us"] = min(care_t) * 1e6
    vp_step = vpflip_step_latency(steps=20000 if quick else 200000, warmup=1000)

    # ---- the whole run, and the overhead of simulate() over the C++ loop --------------------
    print("whole run and simulate() overhead ...", flush=True)
    core_cfg = build_core_config(scen)
    params_s, cfg, alloc, simc = core_cfg.params, core_cfg.regulation, core_cfg.allocator, core_cfg.sim
    ctrl = _core.RegulationController.__members__[scen["scenario"]["controller"].upper()]
    sim_t, loop_t, core_t, core_loop_t = [], [], [], []
    for _ in range(rep_fast):  # interleaved, so load drifts hit all three alike
        t0 = time.perf_counter()
        r = vpflip.simulate(scen, figures=False)  # no out: nothing is written, no figures
        sim_t.append(time.perf_counter() - t0)
        loop_t.append(float(r.metrics["wall_time_s"]))
        t0 = time.perf_counter()
        raw = _core.run_regulation(params=params_s, controller=ctrl, control_config=cfg,
                                   allocator_options=alloc, sim_config=simc)
        core_t.append(time.perf_counter() - t0)
        core_loop_t.append(float(raw["wall_time_s"]))
    steps = int(r.metrics["steps"])
    if "p50_us" not in vp_step:
        per = [w / steps * 1e6 for w in loop_t]
        vp_step.update({"steps": steps, "p50_us": statistics.median(per), "median_us": statistics.median(per),
                        "min_us": min(per)})
    tm["control_step"] = {"peer": peer_step, "vpflip": vp_step,
                          "ratio_peer_over_vpflip_median": peer_step["median_us"] / vp_step["p50_us"],
                          "ratio_peer_over_vpflip_min": peer_step["min_us"] / vp_step["min_us"]}
    tm["run"] = {
        "duration_s": t_run, "steps": steps,
        "peer_loop": summary(peer_run_times, "s"),
        "vpflip_simulate": summary(sim_t, "s"),
        "vpflip_cpp_loop_wall_time": summary(loop_t, "s"),
        "ratio_peer_over_vpflip_simulate": statistics.median(peer_run_times) / statistics.median(sim_t),
        "ratio_peer_over_vpflip_cpp_loop": statistics.median(peer_run_times) / statistics.median(loop_t),
    }
    med_sim, med_loop, med_core = (statistics.median(v) for v in (sim_t, loop_t, core_t))
    tm["simulate_overhead"] = {
        "vpflip_simulate": summary(sim_t, "ms"),
        "core_run_regulation_call": summary(core_t, "ms"),
        "cpp_loop_wall_time": summary(loop_t, "ms"),
        "core_call_cpp_loop_wall_time": summary(core_loop_t, "ms"),
        "ratio_simulate_over_cpp_loop": med_sim / med_loop,
        "ratio_simulate_over_core_call": med_sim / med_core,
        "ratio_core_call_over_cpp_loop": med_core / statistics.median(core_loop_t),
        "target_ratio_max": 1.10,
        "within_target": bool(med_sim / med_loop <= 1.10),
    }
    out["config"]["load_average_1min_end"] = os.getloadavg()[0]
    return out


# --------------------------------------------------------------------------------------------
# report
# --------------------------------------------------------------------------------------------

def _fmt_t(v_s: float) -> str:
    if not math.isfinite(v_s):
        return f"{'n/a':>11s}"
    if v_s >= 1.0:
        return f"{v_s:8.3f} s "
    if v_s >= 1e-3:
        return f"{v_s * 1e3:8.3f} ms"
    return f"{v_s * 1e6:8.2f} us"


def report(res: dict[str, Any]) -> None:
    c, ag, tm = res["config"], res["agreement"], res["timings"]
    print()
    print(f"vpflip {c['vpflip']} vs NumPy {c['numpy']} / SciPy {c['scipy']} peer (bench/peer.py), "
          f"OPENBLAS_NUM_THREADS={c['openblas_num_threads']}, {c['cpu_count']} CPUs, load "
          f"{c['load_average_1min']:.2f} -> {c['load_average_1min_end']:.2f}"
          f"{', QUICK (reduced sizes)' if c['quick'] else ''}")
    print()
    print("Agreement (the peer computes the same thing)")
    s = ag["step"]
    print(f"  control step at vpflip's logged states ({s['steps_checked']} steps of the 6 s run): "
          f"thrust rel {s['thrust_max_rel_diff']:.1e}, torque rel {s['torque_max_rel_diff']:.1e} "
          f"(/peak {s['torque_max_diff_over_peak_torque']:.1e}), alpha {s['alpha_max_abs_diff_rad']:.1e} rad, "
          f"applied wrench {s['applied_wrench_max_abs_diff_N_or_Nm']:.1e}, saturation flags differ at "
          f"{s['saturation_flag_mismatch_steps']} steps")
    r = ag["run"]
    print(f"  closed-loop run ({r['duration_s']:.0f} s, {r['rows_compared']} rows): max |dx| position "
          f"{r['max_position_diff_m']:.1e} m, Euler {r['max_euler_diff_rad']:.1e} rad, R entries "
          f"{r['max_R_entry_diff']:.1e}, alpha {r['max_alpha_diff_rad']:.1e} rad")
    fp, fe = r["final_position_vpflip_m"], r["final_euler_vpflip_rad"]
    print(f"    final position vpflip ({fp[0]:.6f}, {fp[1]:.6f}, {fp[2]:.6f}) m, peer differs by "
          f"{r['final_position_diff_m']:.1e} m; final Euler vpflip ({fe[0]:.6f}, {fe[1]:.6f}, {fe[2]:.6f}) "
          f"rad, peer differs by {r['final_euler_diff_rad']:.1e} rad")
    for name, by_method in ag["sweep"].items():
        print(f"  {name} sweep vs vpflip.riccati_sweep (both rtol = atol = 1e-8): " + ", ".join(
            f"{m} K max rel {a['K_max_rel_diff']:.1e}, s {a['s_max_rel_diff_over_peak']:.1e}"
            for m, a in by_method.items()))
    t = ag["tpbvp"]
    print(f"  TPBVP plain solve_bvp vs vpflip: max |dx| {t['max_state_diff']:.1e} (position "
          f"{t['max_position_diff_m']:.1e} m), nodes {t['plain_nodes']} vs {t['vpflip_nodes']}")
    print()
    hdr = f"  {'':46s} {'peer median':>12s} {'peer min':>12s} {'vpflip median':>14s} {'vpflip min':>12s} {'ratio':>8s}"
    print("Timings (peer / vpflip; ratio of medians)")
    print(hdr)

    def row(name, pm, pn, vm, vn, note=""):
        ratio = pm / vm
        print(f"  {name:46s} {_fmt_t(pm):>12s} {_fmt_t(pn):>12s} {_fmt_t(vm):>14s} {_fmt_t(vn):>12s} "
              f"{ratio:7.0f}x {note}" if ratio >= 100 else
              f"  {name:46s} {_fmt_t(pm):>12s} {_fmt_t(pn):>12s} {_fmt_t(vm):>14s} {_fmt_t(vn):>12s} "
              f"{ratio:7.1f}x {note}")

    cs = tm["control_step"]
    row("geometric control step (+ allocation)", cs["peer"]["median_us"] * 1e-6, cs["peer"]["min_us"] * 1e-6,
        cs["vpflip"]["p50_us"] * 1e-6, cs["vpflip"]["min_us"] * 1e-6)
    print(f"  {'':46s} of which scipy.linalg.solve_continuous_are alone: median "
          f"{cs['peer']['care_only_median_us']:.1f} us, min {cs['peer']['care_only_min_us']:.1f} us")
    if "p99_us" in cs["vpflip"]:
        print(f"  {'':46s} peer p99 {cs['peer']['p99_us']:.1f} us; vpflip p99 {cs['vpflip']['p99_us']:.2f} us, "
              f"p99.9 {cs['vpflip'].get('p999_us', float('nan')):.2f} us, max {cs['vpflip'].get('max_us', float('nan')):.1f} us")
    print(f"  {'':46s} vpflip figure: {cs['vpflip']['source']}")
    if "note" in cs["vpflip"]:
        print(f"  {'':46s} NOTE: {cs['vpflip']['note']}")
    ru = tm["run"]
    pr = ru["peer_loop"]
    row(f"whole run ({ru['duration_s']:.0f} s, {ru['steps']} steps) vs simulate()", pr["median_s"], pr["min_s"],
        ru["vpflip_simulate"]["median_s"], ru["vpflip_simulate"]["min_s"])
    row("whole run vs the C++ loop (wall_time_s)", pr["median_s"], pr["min_s"],
        ru["vpflip_cpp_loop_wall_time"]["median_s"], ru["vpflip_cpp_loop_wall_time"]["min_s"])
    for name, sw in tm["sweep"].items():
        v = sw["vpflip_cvodes_BDF"]
        for m in SWEEP_METHODS:
            p = sw[f"peer_solve_ivp_{m}"]
            row(f"{name} sweep (solve_ivp {m} vs CVODES BDF)", p["median_ms"] * 1e-3, p["min_ms"] * 1e-3,
                v["median_ms"] * 1e-3, v["min_ms"] * 1e-3, f"(steps {p['steps']} vs {v['steps']})")
    sb = tm["sweep_both"]
    row("both sweeps (each side's best, medians summed)", sb["peer_best_median_sum_ms"] * 1e-3, math.nan,
        sb["vpflip_cvodes_BDF_median_sum_ms"] * 1e-3, math.nan)
    tp = tm["tpbvp"]
    row("TPBVP (plain solve_bvp FD Jacobian vs cached)", tp["peer_plain_solve_bvp_fd_jacobian"]["median_s"],
        tp["peer_plain_solve_bvp_fd_jacobian"]["min_s"], tp["vpflip_cached_solve"]["median_s"],
        tp["vpflip_cached_solve"]["min_s"],
        f"(+ {tp['peer_plain_derivation_lambdify']['median_s']:.2f} s plain derivation once)")
    ov = tm["simulate_overhead"]
    print()
    print("Overhead of vpflip.simulate() over the same run driven from C++ (medians)")
    print(f"  simulate() {ov['vpflip_simulate']['median_ms']:.2f} ms, direct _core.run_regulation "
          f"{ov['core_run_regulation_call']['median_ms']:.2f} ms, C++ loop wall_time_s "
          f"{ov['cpp_loop_wall_time']['median_ms']:.2f} ms")
    print(f"  simulate / C++ loop = {ov['ratio_simulate_over_cpp_loop']:.3f}, simulate / direct call = "
          f"{ov['ratio_simulate_over_core_call']:.3f}, direct call / its loop = "
          f"{ov['ratio_core_call_over_cpp_loop']:.3f}: "
          f"{'within' if ov['within_target'] else 'ABOVE'} the 10 % target")


def _finite(v: Any) -> Any:
    """JSON-safe copy: NumPy scalars to Python, non-finite floats to None."""
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    return v


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one or two repeats, reduced sizes (smoke test)")
    ap.add_argument("--json", metavar="FILE", help="write every figure to FILE as JSON")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    res = measure(args)
    res["config"]["total_time_s"] = time.perf_counter() - t0
    report(res)
    print(f"\ntotal {res['config']['total_time_s']:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(_finite(res), indent=2, allow_nan=False) + "\n")
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
