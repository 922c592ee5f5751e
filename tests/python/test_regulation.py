"""The paper's regulation flip (section 6-2): geometric SDRE against the GPGV baseline."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import vpflip
from vpflip.output import save_run
from vpflip.scenario import ScenarioError, load_scenario
from vpflip.simulation import simulate


@pytest.fixture(scope="module")
def geometric():
    return simulate(load_scenario("regulation-geometric"))


@pytest.fixture(scope="module")
def gpgv():
    return simulate(load_scenario("regulation-gpgv"))


def test_both_controllers_reach_the_target(geometric, gpgv):
    # Measured: 0.0368 m (geometric), 0.0144 m (GPGV); the bounds are 1.5x.
    for run, bound in ((geometric, 0.055), (gpgv, 0.022)):
        assert run.ok, run.message
        assert run.metrics["final_position_error_m"] < bound
        assert run.metrics["steps"] == 6000
        assert np.all(np.isfinite(run.states))


def test_geometric_flip_ends_at_roll_minus_pi_while_pi_is_commanded(geometric):
    # Fig. 13 and section 6-3: "the commanded flip value was set pi, though the geometric
    # control flipped -pi" -- R_d is commanded, not the angles.
    phi_end = geometric.metrics["final_euler_rad"][0]
    assert phi_end == pytest.approx(-math.pi, abs=0.05)
    assert geometric.log["euler_des"][-1, 0] == pytest.approx(math.pi, abs=0.05)


def test_gpgv_jumps_and_ends_at_plus_pi(gpgv):
    assert gpgv.metrics["final_euler_rad"][0] == pytest.approx(math.pi, abs=0.05)
    # the sudden flip: GPGV's roll rate peaks higher than the geometric one's
    t, phi_dot = gpgv.t, gpgv.log["x"][:, vpflip.StateIndex.DPHI]
    assert np.abs(phi_dot[(t >= 1.0) & (t < 2.0)]).max() > 5.0


def test_geometric_flip_is_smoother_than_gpgv(geometric, gpgv):
    rate = lambda run: np.abs(run.log["x"][:, vpflip.StateIndex.DPHI]).max()
    assert rate(geometric) < rate(gpgv)


def test_psi_goes_to_zero(geometric):
    assert geometric.metrics["final_psi"] < 3.3e-8  # measured 2.19e-8 (1.5x)
    assert geometric.log["psi"].max() > 1.0  # the flip does open a large attitude error


def test_geometric_run_saturates_fewer_steps_than_gpgv(geometric, gpgv):
    assert geometric.metrics["blade_saturation_fraction"] < gpgv.metrics["blade_saturation_fraction"]


def test_det_r_stays_one_with_rk4_and_with_the_lie_group_step(geometric):
    # RK4 on Rdot = R hat(xi2dot) (eq. 7): measured 1.3e-12 at dt = 1 ms, fifth-order steps.
    assert geometric.metrics["max_abs_det_R_minus_1"] <= 1e-10
    lie = simulate(load_scenario("regulation-geometric").with_overrides(
        **{"simulation.attitude_integrator": "lie_group"}))
    assert lie.ok
    assert lie.metrics["max_abs_det_R_minus_1"] <= 1e-13
    assert lie.metrics["final_position_error_m"] == pytest.approx(
        geometric.metrics["final_position_error_m"], rel=0.05, abs=1e-3)


def test_no_riccati_failures_on_the_paper_runs(geometric, gpgv):
    assert geometric.metrics["riccati_failed_steps"] == 0
    assert gpgv.metrics["riccati_failed_steps"] == 0


@pytest.mark.parametrize("name", ["regulation-geometric", "regulation-gpgv"])
def test_converged_allocation_makes_the_result_step_size_independent(name):
    base = load_scenario(name).with_overrides(**{"allocation.mode": "converged"})
    e1 = simulate(base).metrics["final_position_error_m"]
    e05 = simulate(base.with_overrides(**{"simulation.dt": 5e-4})).metrics["final_position_error_m"]
    assert e05 == pytest.approx(e1, rel=0.05)


def test_rigid_body_plant_flips_too():
    run = simulate(load_scenario("regulation-geometric").with_overrides(
        **{"simulation.plant": "rigid_body", "simulation.attitude_integrator": "lie_group"}))
    assert run.ok, run.message
    assert run.metrics["final_position_error_m"] < 0.055  # measured 0.0368 m (1.5x)
    assert run.metrics["final_psi"] < 3.3e-8  # measured 2.17e-8 (1.5x)


def test_metrics_carry_every_design_key(geometric):
    keys = {"final_position_error_m", "final_euler_rad", "final_euler_from_R_rad",
            "max_abs_det_R_minus_1", "blade_saturation_fraction", "peak_thrust_N", "min_thrust_N",
            "peak_torque_Nm", "final_psi", "blade_sign_change_time_s", "dt_s", "steps",
            "wall_time_s", "readings", "scenario"}
    assert keys <= set(geometric.metrics)
    assert len(geometric.metrics["final_euler_from_R_rad"]) == 3
    assert len(geometric.metrics["peak_torque_Nm"]) == 3
    assert geometric.metrics["readings"]["q_t"]["Q_t_diagonal"] == [5.0] * 6


def test_run_writes_metrics_csv_and_figures_and_refuses_to_overwrite(tmp_path, geometric):
    out = tmp_path / "run"
    save_run(geometric, out)
    m = json.loads((out / "metrics.json").read_text())
    assert m["final_position_error_m"] == pytest.approx(geometric.metrics["final_position_error_m"])
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in ["t", *vpflip.STATE_NAMES, "T_cmd", "tau_phi_cmd", "T", "tau_psi", "alpha1", "ct4",
                "R11", "R33"]:
        assert col in header
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) == 1 + 6001
    pngs = sorted(p.name for p in (out / "figures").glob("*.png"))
    assert len(pngs) == 8
    with pytest.raises(FileExistsError, match="not empty"):
        save_run(geometric, out)
    save_run(geometric, out, force=True, figures=False)


@pytest.mark.parametrize(
    "overrides,message",
    [
        ({"flip.t1": 2.0, "flip.t2": 1.0}, r"flip\.t2 = 1\.0 must be > flip\.t1 = 2\.0"),
        ({"flip.t2": 9.0}, r"flip\.t2 = 9\.0 must be <= simulation\.t_final"),
        ({"weights.R_o": [1.0, -1.0, 1.0]}, r"weights\.R_o"),
        ({"weights.Q_t": [5, 5, 5, -1, 5, 5]}, r"weights\.Q_t"),
        ({"simulation.dt": 0.0}, r"simulation\.dt = 0\.0: must be > 0"),
    ],
)
def test_bad_scenario_values_fail_before_anything_runs(overrides, message):
    with pytest.raises(ScenarioError, match=message):
        load_scenario("regulation-geometric").with_overrides(**overrides)
