"""The vehicle as it flies (issue 12): each effect is off by default, and each does what it models."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
from scipy import signal

import vpflip
from vpflip.cli import main
from vpflip.output import trajectory_csv
from vpflip.scenario import load_scenario


def _hover(**overrides):
    """Hover at the origin (no flip), with overrides."""
    base = {"flip.enabled": False, "target.position": [0.0, 0.0, 0.0], "simulation.plant": "rigid_body",
            "simulation.attitude_integrator": "lie_group"}
    base.update(overrides)
    return load_scenario("regulation-geometric").with_overrides(**base)


def test_every_effect_is_off_by_default_and_the_paper_runs_fly_their_base_plants():
    for name in ("regulation-geometric", "regulation-gpgv", "tracking"):
        run = vpflip.simulate(name, record_log=False) if name != "tracking" else None
        s = load_scenario(name)
        for table in ("actuator", "mismatch", "wind", "sensing", "faults"):
            assert s[table] == vpflip.scenario.defaults()[table], (name, table)
        if run is not None:
            assert "alpha_actual" not in (run.log or {})
    log = vpflip.simulate(_hover(**{"simulation.t_final": 0.5})).log
    assert "alpha_actual" not in log and "x_measured" not in log


def test_turbulence_has_the_dryden_psd():
    # Welch's estimate of each axis against the analytic one-sided PSD, within 15 % (averaged
    # over 1/3-octave bands) from 0.05 rad/s to a third of the Nyquist frequency.
    d = vpflip.DrydenConfig(sigma=[1.0, 0.8, 0.6], length=[30.0, 30.0, 8.0])
    dt, V, n = 0.02, 5.0, 2 ** 19
    gen = vpflip.DrydenTurbulence(config=d, airspeed=V, dt=dt, seed=11)
    y = gen.sample(n)
    for axis in range(3):
        f, p = signal.welch(y[:, axis], fs=1.0 / dt, nperseg=2 ** 13)  # one-sided, per Hz
        omega, phi = 2 * np.pi * f[1:], p[1:] / (2 * np.pi)            # per rad/s
        model = np.array([gen.psd(axis=axis, omega=w) for w in omega])
        edges = np.geomspace(0.05, np.pi / dt / 3, 20)
        for lo, hi in zip(edges[:-1], edges[1:]):
            band = (omega >= lo) & (omega < hi)
            if band.sum() >= 3:
                ratio = phi[band].mean() / model[band].mean()
                assert 0.85 < ratio < 1.15, (axis, lo, ratio)
        # ~870 correlation times (T = L / V = 6 s in 10^4 s): the sample variance is within ~5 % (1 sigma)
        assert np.var(y[:, axis]) == pytest.approx(d.sigma[axis] ** 2, rel=0.15)


def test_the_same_seed_gives_the_same_run_bit_for_bit_and_another_seed_another():
    s = _hover(**{"simulation.t_final": 2.0, "wind.mean": [3.0, 0.0, 0.0], "wind.turbulence": "light",
                  "sensing.position_sigma": 0.01, "sensing.attitude_sigma": 0.01})
    a, b = vpflip.simulate(s), vpflip.simulate(s)
    c = vpflip.simulate(s.with_overrides(**{"wind.seed": 2}))
    d = vpflip.simulate(s.with_overrides(**{"sensing.seed": 2}))
    assert np.array_equal(a.log["x"], b.log["x"]) and np.array_equal(a.log["wind"], b.log["wind"])
    assert not np.array_equal(a.log["wind"], c.log["wind"])
    assert np.array_equal(a.log["wind"], d.log["wind"]) and not np.array_equal(a.log["x_measured"], d.log["x_measured"])


def test_a_mass_mismatch_moves_the_hover_blade_angle_as_the_allocation_predicts():
    run = vpflip.simulate(_hover(**{"simulation.t_final": 25.0, "mismatch.mass": 1.2}))
    assert run.ok
    p = vpflip.QuadrotorParams.paper()
    alloc = vpflip.VariablePitchAllocator(params=p)
    # the plant weighs 1.2 m g, so the blades settle where four equal C_T give 1.2 m g (eqs. 8, 21)
    expected = alloc.alpha_from_ct(np.full(4, 1.2 * p.weight / (4 * alloc.thrust_scale)))
    np.testing.assert_allclose(run.log["alpha_actual"][-1], expected, atol=1e-5)
    assert np.abs(run.log["alpha_actual"][-1] - alloc.alpha_from_ct(alloc.hover_ct())).min() > 0.01
    # and the vehicle sags where the LQR's u_z supplies the 0.2 g: z = -0.2 g / K_t(2, 2)
    lqr_gain = vpflip.care(*vpflip.translation_sdc(params=p), np.diag([5.0] * 6), np.eye(3))
    K = np.linalg.solve(np.eye(3), vpflip.translation_sdc(params=p)[1].T @ lqr_gain)
    assert run.log.position[-1, 2] == pytest.approx(-0.2 * p.gravity / K[2, 2], rel=1e-3)


def test_a_rate_limit_bounds_the_logged_blade_rate():
    run = vpflip.simulate(load_scenario("regulation-geometric").with_overrides(
        **{"actuator.time_constant": 0.005, "actuator.rate_limit": 15.0}))
    rate = np.abs(run.log["alpha_rate"]).max()
    assert rate == pytest.approx(15.0)  # reached, never exceeded
    assert run.metrics["peak_blade_rate_rad_s"] == pytest.approx(15.0)
    lag_only = vpflip.simulate(load_scenario("regulation-geometric").with_overrides(**{"actuator.time_constant": 0.005}))
    assert lag_only.metrics["peak_blade_rate_rad_s"] > 30.0


def test_a_stuck_blade_shows_in_the_applied_yaw_torque_and_the_csv_has_the_actual_blades():
    s = _hover(**{"simulation.t_final": 1.0, "faults.rotor": 2, "faults.t_start": 0.5, "faults.stuck": True,
                  "faults.stuck_alpha": 0.1})
    run = vpflip.simulate(s)
    t, tau_psi = run.log["t"], run.log["wrench_actual"][:, vpflip.WrenchIndex.TAU_PSI]
    assert np.abs(tau_psi[t < 0.5]).max() < 1e-3
    assert tau_psi[t >= 0.5][0] < -1e-3  # rotor 2 reacts positively in yaw (eq. 11): less pitch, negative
    assert np.all(run.log["alpha_actual"][t >= 0.5, 1] == 0.1)
    rows = list(csv.reader(io.StringIO(trajectory_csv(run.log, attitude_plant=True))))
    header = rows[0]
    for col in ("alpha_actual2", "T_actual", "tau_psi_actual", "v_air_x", "wind_z"):
        assert col in header
    assert header[:13] == ["t", "x", "y", "z", "phi", "theta", "psi", "dx", "dy", "dz", "dphi", "dtheta", "dpsi"]
    noisy = vpflip.simulate(s.with_overrides(**{"sensing.position_sigma": 0.01}))
    noisy_header = trajectory_csv(noisy.log, attitude_plant=True).splitlines()[0].split(",")
    assert "x_meas" in noisy_header and "dpsi_meas" in noisy_header


@pytest.mark.parametrize("override,message", [
    ("actuator.time_constant=-0.01", "actuator.time_constant = -0.01: must be >= 0"),
    ("faults.rotor=5", "faults.rotor = 5: must be 0 (none) or 1..4"),
    ("sensing.position_sigma=-1", "sensing.position_sigma = -1: must be >= 0"),
    ("wind.mean=[nan,0,0]", "wind.mean = [nan, 0, 0]: must be a list of 3 finite numbers"),
    ("sensing.delay_steps=64", "sensing.delay_steps = 64 control periods of 0.001 s is longer than the run"),
    ("actuator.rate_limit=5", "actuator.rate_limit = 5.0 needs actuator.time_constant > 0"),
    ("wind.turbulence=light", "wind.turbulence = 'light' needs wind.airspeed > 0"),
])
def test_bad_effects_are_refused_with_the_key_before_anything_runs(tmp_path, capsys, override, message):
    out = tmp_path / "run"
    extra = ["--set", "simulation.t_final=0.05", "--set", "flip.enabled=false"] if "delay_steps" in override else []
    assert main(["run", "regulation-geometric", "--set", override, *extra, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()
