"""The NumPy/SciPy peer of bench/peer.py computes what vpflip computes, and bench/compare.py runs.

The tolerances are set from what separates the two implementations, never from timings (none
are asserted):
  - control step: the only non-identical arithmetic is the CARE of eq. 27 (SciPy's Schur method
    against vpflip's warm-started Newton-Kleinman, which stops at a relative residual of 1e-12 and
    accepts up to 1e-10). Measured: thrust 2e-14 relative, torque 3e-11 relative (1.4e-12 N m
    against a 1 N m peak), blade angles 3e-12 rad. The bounds (1e-10 thrust, 1e-8 torque, 1e-9 rad)
    leave room for another BLAS while any modelling difference (a reading, a sign, a drag term)
    shows at 1e-4 or more.
  - closed loop: both are the same discrete map, so the per-step differences above only propagate;
    measured max state difference 4e-12 over the whole 6 s. Bound: 1e-8 over the first 2 s
    (through the flip).
  - sweeps: both are adaptive BDF integrations at rtol = atol = 1e-8, so they agree to the global
    integration error: measured K 2.5e-7 and s 2.8e-7 relative (attitude). Bound: 2e-6.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import vpflip

BENCH = Path(__file__).resolve().parents[2] / "bench"


def _load(name: str):
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.spec_from_file_location(name, BENCH / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod


peer = _load("peer")


@pytest.fixture(scope="module")
def scenario():
    return vpflip.load_scenario("regulation-geometric")


@pytest.fixture(scope="module")
def vp_run(scenario):
    result = vpflip.simulate(scenario)
    assert result.ok, result.message
    return result


def _rows_to_check(t: np.ndarray) -> np.ndarray:
    """Every 7th step, plus every step around the flip's start and end (eq. 30's switches)."""
    dense = np.nonzero(((t > 0.98) & (t < 1.05)) | ((t > 1.98) & (t < 2.05)))[0]
    return np.union1d(np.arange(0, t.size, 7), dense)


def test_peer_control_step_matches_vpflip_log(scenario, vp_run):
    log = vp_run.log
    step = peer.GeometricStep(peer.setup_from_scenario(scenario))
    ct_hover = np.asarray(vpflip.VariablePitchAllocator(vpflip.QuadrotorParams.paper()).hover_ct())
    rows = _rows_to_check(log["t"])
    assert rows.size > 900
    for k in rows:
        x, R = log["x"][k], log["R"][k].reshape(3, 3)
        ct_prev = log["ct"][k - 1] if k > 0 else ct_hover
        out = step.step(float(log["t"][k]), x, R, x[9:12], ct_prev)
        w_vp, w_pe = log["wrench_cmd"][k], out["wrench"]
        where = f"step {k} (t = {log['t'][k]:.3f} s)"
        assert abs(w_pe[0] - w_vp[0]) <= 1e-10 * abs(w_vp[0]), where
        assert np.linalg.norm(w_pe[1:] - w_vp[1:]) <= 1e-8 * np.linalg.norm(w_vp[1:]) + 1e-13, where
        np.testing.assert_allclose(out["alpha"], log["alpha"][k], rtol=0, atol=1e-9, err_msg=where)
        np.testing.assert_allclose(out["applied"], log["wrench_applied"][k], rtol=1e-8, atol=1e-12,
                                   err_msg=where)
        np.testing.assert_array_equal(out["saturated"], log["saturated"][k].astype(bool), err_msg=where)
        assert abs(out["psi"] - log["psi"][k]) <= 1e-12, where
    assert step.failed_solves == 0
    # the check is not vacuous: the run flips, saturates the blades and commands real torques
    assert np.any(log["saturated"][rows])
    assert np.abs(log["wrench_cmd"][rows, 1:]).max() > 0.1


def test_the_step_check_discriminates_readings(scenario):
    """The bounds above are tight enough to see a reading: against a vpflip run with eq. 22's
    printed drag term (-m D instead of -D/m), the default peer is far off."""
    other = vpflip.simulate(scenario.with_overrides(**{"readings.translation_drag": "paper_minus_m_d"}))
    step = peer.GeometricStep(peer.setup_from_scenario(scenario))
    k = 500
    x = other.log["x"][k]
    out = step.step(float(other.log["t"][k]), x, other.log["R"][k].reshape(3, 3), x[9:12],
                    other.log["ct"][k - 1])
    assert abs(out["wrench"][0] - other.log["wrench_cmd"][k, 0]) > 1e-4 * abs(other.log["wrench_cmd"][k, 0])


def test_peer_closed_loop_matches_vpflip_through_the_flip(scenario, vp_run):
    t_final = 2.0
    pe = peer.simulate_regulation(peer.setup_from_scenario(scenario), t_final=t_final)
    n = pe["t"].size
    assert n == int(round(t_final / 1e-3)) + 1
    vp = vp_run.log
    np.testing.assert_array_equal(pe["t"], vp["t"][:n])
    np.testing.assert_allclose(pe["x"], vp["x"][:n], rtol=0, atol=1e-8)
    np.testing.assert_allclose(pe["R"], vp["R"][:n], rtol=0, atol=1e-8)
    np.testing.assert_allclose(pe["alpha"], vp["alpha"][:n], rtol=0, atol=1e-8)
    np.testing.assert_allclose(pe["wrench_applied"], vp["wrench_applied"][:n], rtol=0, atol=1e-8)
    assert vp["x"][n - 1, 3] < -3.0  # the run has flipped (phi near -pi, as in the paper)


def test_peer_rejects_readings_it_does_not_implement(scenario):
    for key, value in (("simulation.plant", "rigid_body"), ("simulation.attitude_integrator", "lie_group"),
                       ("allocation.mode", "converged"), ("readings.thrust_projection", "row")):
        with pytest.raises(ValueError, match=key.split(".")[1]):
            peer.setup_from_scenario(scenario.with_overrides(**{key: value}))


@pytest.mark.parametrize("name", ["translation", "attitude"])
def test_peer_sweep_matches_vpflip_riccati_sweep(name):
    compare_dre = _load("compare_dre")
    reference = compare_dre.flip_reference()
    times, states = np.asarray(reference.times), np.asarray(reference.states)
    sub = {"translation": (vpflip.DreSubsystem.TRANSLATION, vpflip.TrackingWeights.translation_paper()),
           "attitude": (vpflip.DreSubsystem.ATTITUDE, vpflip.TrackingWeights.attitude_paper())}[name]
    sched = vpflip.riccati_sweep(params=vpflip.QuadrotorParams.paper(), reference=reference,
                                 subsystem=sub[0], weights=sub[1])
    sol = peer.riccati_sweep(times, states, name)
    grid = np.linspace(reference.t_initial, reference.t_final, 301)
    K_v, s_v = sched.evaluate(grid)
    K_p, s_p = peer.sweep_gains(sol, grid)
    rel_K = np.linalg.norm(K_v - K_p, axis=(1, 2)) / np.linalg.norm(K_v, axis=(1, 2))
    rel_s = np.linalg.norm(s_v - s_p, axis=1) / np.max(np.linalg.norm(s_v, axis=1))
    assert rel_K.max() < 2e-6
    assert rel_s.max() < 2e-6
    # the reference interpolation is vpflip's (cubic Hermite with the same slopes)
    spline = peer.reference_spline(times, states)
    for t in grid[::10]:
        np.testing.assert_allclose(spline(t), reference.evaluate(t), rtol=0, atol=1e-12)


@pytest.mark.bench  # a benchmark script's smoke run: make bench-smoke
def test_compare_quick_writes_json(tmp_path):
    out = tmp_path / "bench.json"
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg")
    proc = subprocess.run([sys.executable, str(BENCH / "compare.py"), "--quick", "--json", str(out)],
                          env=env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert "Agreement" in proc.stdout and "Timings" in proc.stdout
    data = json.loads(out.read_text())
    assert data["config"]["quick"] is True
    assert set(data["agreement"]) == {"step", "run", "sweep", "tpbvp"}
    assert set(data["timings"]) >= {"control_step", "run", "sweep", "tpbvp", "simulate_overhead"}
    cs = data["timings"]["control_step"]
    for key in ("median_us", "min_us", "p99_us"):
        assert cs["peer"][key] > 0
    assert cs["vpflip"]["p50_us"] > 0 and cs["vpflip"]["source"]
    assert cs["ratio_peer_over_vpflip_median"] > 0
    run = data["timings"]["run"]
    for key in ("peer_loop", "vpflip_simulate", "vpflip_cpp_loop_wall_time"):
        assert run[key]["median_s"] > 0 and run[key]["min_s"] > 0
    for name in ("translation", "attitude"):
        sw = data["timings"]["sweep"][name]
        assert sw["vpflip_cvodes_BDF"]["median_ms"] > 0 and sw["peer_solve_ivp_BDF"]["median_ms"] > 0
        assert data["agreement"]["sweep"][name]["BDF"]["K_max_rel_diff"] < 2e-6
    tp = data["timings"]["tpbvp"]
    assert tp["vpflip_cached_solve"]["median_s"] > 0
    assert tp["peer_plain_solve_bvp_fd_jacobian"]["median_s"] > 0
    ov = data["timings"]["simulate_overhead"]
    for key in ("ratio_simulate_over_cpp_loop", "ratio_simulate_over_core_call"):
        assert ov[key] > 0
    # the agreement figures it prints are the ones the tests above assert
    assert data["agreement"]["step"]["thrust_max_rel_diff"] < 1e-10
    assert data["agreement"]["step"]["alpha_max_abs_diff_rad"] < 1e-9
    assert data["agreement"]["run"]["max_position_diff_m"] < 1e-8
