"""SDDRE tracking of the optimal flip (sections 5 and 6-1): TPBVP, backward sweeps, forward run."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vpflip
from vpflip.output import save_run
from vpflip.scenario import ScenarioError, load_scenario
from vpflip.simulation import simulate, simulate_tracking


@pytest.fixture(scope="module")
def tracking():
    return simulate(load_scenario("tracking"))


def test_tracking_flips_and_ends_near_the_target(tracking):
    assert tracking.ok, tracking.message
    m = tracking.metrics
    assert m["final_euler_rad"][0] == pytest.approx(math.pi, abs=0.05)
    assert m["final_position_error_m"] < 0.045  # measured 0.0302 m (1.5x)
    assert m["steps"] == 3000


def test_tracking_error_is_zero_at_the_start_and_stays_bounded(tracking):
    m = tracking.metrics
    assert m["tracking_error_initial_m"] == 0.0
    assert m["tracking_error_max_m"] < 0.045  # measured 0.0302 m, at the end (1.5x)
    err = np.linalg.norm(tracking.log["x"][:, :3] - tracking.log["reference"][:, :3], axis=1)
    # section 6-3: the error grows towards the end of the motion
    assert err[-1] > err[len(err) // 4]


def test_blades_change_sign_once_the_reference_has_rolled_past_half_a_turn(tracking):
    t_sign = tracking.metrics["blade_sign_change_time_s"]
    assert t_sign is not None
    ref_phi = tracking.log["reference"][:, vpflip.StateIndex.PHI]
    t_half = tracking.t[np.argmax(ref_phi >= math.pi / 2)]
    assert t_sign > t_half - 0.2


def test_tracking_on_a_reference_given_as_arrays_matches_the_tpbvp_run(tracking):
    t = tracking.t
    states = tracking.trajectory.states(t)
    again = simulate_tracking(load_scenario("tracking"), t, states)
    assert again.ok
    np.testing.assert_allclose(again.log["x"], tracking.log["x"], atol=1e-12)


def test_tracking_a_hover_reference_holds_position():
    t = np.linspace(0.0, 2.0, 201)
    states = np.zeros((t.size, 12))
    states[:, 0:3] = [0.5, -0.2, 1.0]
    s = load_scenario("tracking").with_overrides(**{"simulation.t_final": 2.0, "trajectory.tf": 2.0,
                                                     "simulation.initial_position": [0.5, -0.2, 1.0]})
    run = simulate_tracking(s, t, states)
    assert run.ok
    assert run.metrics["tracking_error_max_m"] < 1e-6


def test_reference_with_non_increasing_times_is_rejected():
    t = np.array([0.0, 1.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="increasing"):
        simulate_tracking(load_scenario("tracking"), t, np.zeros((4, 12)))


def test_reference_with_nan_is_rejected():
    t = np.linspace(0, 1, 5)
    x = np.zeros((5, 12))
    x[2, 4] = np.nan
    with pytest.raises(ValueError, match="finite"):
        simulate_tracking(load_scenario("tracking"), t, x)


def test_run_longer_than_the_reference_is_rejected():
    with pytest.raises(ScenarioError, match=r"simulation\.t_final = 4\.0 must be <= trajectory\.tf = 3\.0"):
        load_scenario("tracking").with_overrides(**{"simulation.t_final": 4.0})


def test_non_positive_tracking_weights_are_rejected():
    with pytest.raises(ScenarioError, match=r"tracking\.R_o = 0\.0: must be > 0"):
        load_scenario("tracking").with_overrides(**{"tracking.R_o": 0.0})


@pytest.mark.parametrize("overrides", [{"allocation.mode": "converged"}, {"simulation.dt": 5e-4}])
def test_tracking_succeeds_across_step_size_and_allocation_mode(overrides):
    run = simulate(load_scenario("tracking").with_overrides(**overrides))
    assert run.ok, run.message
    assert run.metrics["final_position_error_m"] < 0.046  # measured 0.0305 m (converged), 0.0300 m (dt = 0.5 ms)


def test_tracking_files_carry_the_reference_columns(tmp_path, tracking):
    save_run(tracking, tmp_path / "run")
    header = (tmp_path / "run" / "trajectory.csv").read_text().splitlines()[0].split(",")
    for col in ("x_ref", "y_ref", "z_ref", "phi_ref", "theta_ref", "psi_ref", "T_cmd", "alpha4"):
        assert col in header
    assert len(list((tmp_path / "run" / "figures").glob("*.png"))) == 9


def test_tracking_records_only_the_readings_it_uses(tracking):
    r = tracking.metrics["readings"]
    assert "sddre_attitude_input_matrix" in r and "translation_drag" in r
    for regulation_only in ("q_t", "theta_des", "omega_d", "eq30_at_t2"):
        assert regulation_only not in r
