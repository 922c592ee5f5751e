"""Convergence order of the closed loop's integrators, against a fine-step run of the same loop.

The controller runs every control_period (4 ms) and holds its command in between, so the plant
sees the same piecewise-constant input at every dt that divides the period; the state at the end
then converges as dt^p, p the integrator's order. Halving dt divides RK4's error by about 16.
The Lie-group step (R exp(h w_bar), w_bar the RK4 mean rate) drops the commutator of the stage
rates, so it is second order once the body rate turns its direction (the rigid body's flip):
halving dt divides its error by about 4.
"""

from __future__ import annotations

import numpy as np
import pytest

import vpflip

PERIOD = 4e-3  # [s]


def final_state(plant: str, integrator: str, dt: float) -> np.ndarray:
    s = vpflip.load_scenario("regulation-geometric").with_overrides(**{
        "simulation.plant": plant, "simulation.attitude_integrator": integrator, "simulation.dt": dt,
        "simulation.control_period": PERIOD, "simulation.t_final": 1.6, "flip.t1": 0.5, "flip.t2": 1.5})
    r = vpflip.simulate(s)
    assert r.ok, r.message
    x = np.asarray(r.log["x"])[-1]
    R = np.asarray(r.log["R"])[-1].reshape(-1) if r.metrics.get("so3_plant") else np.zeros(0)
    return np.concatenate([x, R])


@pytest.mark.parametrize("plant, integrator, ratio, tol", [
    ("paper_eq7", "rk4", 16.0, 2.0),
    ("rigid_body", "rk4", 16.0, 2.0),
    ("rigid_body", "lie_group", 4.0, 0.6),
])
def test_halving_the_step_divides_the_closed_loop_error_by_two_to_the_order(plant, integrator, ratio, tol):
    fine = final_state(plant, integrator, PERIOD / 64)
    e = [np.abs(final_state(plant, integrator, PERIOD / n) - fine).max() for n in (2, 4, 8)]
    # Measured e(dt) / e(dt / 2) at dt = 2 and 1 ms: eq. 7 with RK4 16.6 and 16.2, the rigid body
    # with RK4 17.0 and 16.5, with the Lie-group step 4.01 and 4.05.
    assert e[0] / e[1] == pytest.approx(ratio, abs=tol), e
    assert e[1] / e[2] == pytest.approx(ratio, abs=tol), e
    assert e[2] > 1e-13  # the truncation error, above round-off
