"""Flips beyond the paper (issue 14): the SDRE with the rigid body's SDC pair on SO(3) flies the
pitch, diagonal, full-turn and double flips; the paper's geometric SDRE names the Euler
singularity of the paper's pitch flip; Lee's controller flies the same scenarios."""

from __future__ import annotations

import csv
import io
import math

import numpy as np
import pytest

import vpflip
from vpflip.cli import main
from vpflip.output import trajectory_csv
from vpflip.scenario import load_scenario

MANEUVERS = ("regulation-pitch-flip", "regulation-diagonal-flip", "regulation-2pi-flip",
             "regulation-double-flip")


@pytest.mark.parametrize("name", MANEUVERS)
def test_the_so3_sdre_completes_every_maneuver_on_the_rigid_body(name):
    run = vpflip.simulate(name, record_log=False)
    m = run.metrics
    assert m["ok"], m["failure"]
    assert m["flip_completed"], m["verdict_reasons"]
    assert m["sdc_singular_steps"] == 0 and m["first_sdc_singular_step"] is None
    assert m["riccati_failed_steps"] == 0
    assert m["min_controllability"] is not None and m["min_controllability"] > 0.0
    assert abs(abs(m["flip_angle_rad"]) - m["commanded_flip_rad"]) < 0.1


def test_a_flip_that_ends_leaning_with_its_desired_attitude_is_completed():
    # Trial 5 of the robustness campaign: +1.4 % mass, +8.8 % inertia, a 1.1 ms servo, turbulence and noise. The
    # run ends 1.4 m off target; the outer loop leans R_d by 0.17 rad against that error and the
    # body follows it to 0.01 rad, so the body turned 3.32 rad of the commanded pi: a completed
    # flip that has not settled, not an incomplete one.
    s = load_scenario("regulation-geometric").with_overrides(**{
        "mismatch.mass": 1.0138059965828807, "mismatch.inertia": [1.087511798785136] * 3,
        "actuator.time_constant": 0.001092427083531837, "wind.turbulence": "light", "wind.airspeed": 2.0,
        "wind.seed": 3759483245, "sensing.seed": 3759682003,
        "sensing.position_sigma": 0.005, "sensing.velocity_sigma": 0.01, "sensing.attitude_sigma": 0.002,
        "sensing.rate_sigma": 0.005, "verdict.position_tolerance": 0.5})
    m = vpflip.simulate(s, record_log=False).metrics
    assert m["ok"] and m["final_attitude_error_rad"] < 0.1
    assert abs(abs(m["flip_angle_rad"]) - math.pi) > 0.1, "the trial no longer leans at the end"
    assert m["flip_completed"], m["verdict_reasons"]


def test_a_body_that_turns_once_too_often_has_not_completed_the_flip():
    # The same end attitude after pi + 2 pi: the verdict counts turns.
    run = vpflip.simulate("regulation-2pi-flip", record_log=False)
    from vpflip.metrics import verdict
    m = dict(run.metrics, flip_angle_rad=run.metrics["flip_angle_rad"] + 2 * math.pi)
    v = verdict(load_scenario("regulation-2pi-flip"), m)
    assert run.metrics["flip_completed"] and not v["flip_completed"]
    assert any("turned" in r for r in v["verdict_reasons"])


def test_the_double_flip_turns_the_body_upside_down_twice():
    run = vpflip.simulate("regulation-double-flip")
    rows = list(csv.DictReader(io.StringIO(trajectory_csv(run.log, attitude_plant=True))))
    down = np.array([float(r["R33"]) < 0.0 for r in rows])  # body z axis below the horizon
    starts = np.flatnonzero(down[1:] & ~down[:-1])
    assert len(starts) == 2, f"body z pointed down {len(starts)} times"
    assert not down[0] and not down[-1]
    # ... turning 4 pi about x in all: the turned angle passes 2 pi on the way.
    assert run.metrics["flip_angle_max_rad"] > 4 * math.pi - 0.1


def test_the_papers_geometric_sdre_names_the_euler_singularity_of_the_papers_pitch_flip():
    s = load_scenario("regulation-geometric").with_overrides(**{
        "flip.axis": "pitch", "simulation.plant": "rigid_body", "simulation.attitude_integrator": "lie_group"})
    m = vpflip.simulate(s, record_log=False).metrics
    assert m["ok"] and not m["maneuver_ok"]
    assert m["sdc_singular_steps"] > 0
    assert 1000 <= m["first_sdc_singular_step"] <= 2000  # inside the flip, t1 = 1 s, t2 = 2 s
    assert any("Euler singularity" in r and f"step {m['first_sdc_singular_step']}" in r
               for r in m["verdict_reasons"]), m["verdict_reasons"]
    assert m["min_controllability"] is None  # the paper's controller does not report it


def test_the_log_reports_the_controllability_and_the_singular_steps_along_the_run():
    so3 = vpflip.simulate("regulation-pitch-flip")
    c = so3.log["controllability"]
    assert c.shape == (so3.log["t"].shape[0],)
    assert np.all(np.isfinite(c)) and np.all(c > 0.0)
    assert c.min() == so3.metrics["min_controllability"]
    assert not so3.log["sdc_singular"].any()
    # The weakest point is inside the flip (t1 = 1 s, t2 = 2 s), near the peak body rate: the
    # errors stay small on the geodesic, and sigma_min falls with the rate terms of A22.
    k = np.argmin(c)
    assert 1.0 < so3.log["t"][k] < 2.0 and c[k] < 0.5 * c[0]

    s = load_scenario("regulation-geometric").with_overrides(**{
        "flip.axis": "pitch", "simulation.plant": "rigid_body", "simulation.attitude_integrator": "lie_group"})
    geo = vpflip.simulate(s)
    assert np.all(np.isnan(geo.log["controllability"]))  # the paper's controller reports none
    singular = np.flatnonzero(geo.log["sdc_singular"])
    assert len(singular) == geo.metrics["sdc_singular_steps"]
    assert singular[0] == geo.metrics["first_sdc_singular_step"]


def test_the_so3_sdre_cannot_leave_a_constant_half_turn_error():
    # eq. 30's step to theta_des = pi with the SO(3) pair: Lee's e_R vanishes at a 180-degree
    # error and E has rank 1 there: no torque, no flip, and the run says it was uncontrollable.
    s = load_scenario("regulation-pitch-flip").with_overrides(**{"flip.profile": "eq30"})
    m = vpflip.simulate(s, record_log=False).metrics
    assert not m["flip_completed"]
    assert m["min_controllability"] < 1e-6


@pytest.mark.parametrize("controller", ["lee", "geometric"])
def test_the_other_controllers_fly_the_maneuver_scenarios_by_name(controller, tmp_path, capsys):
    code = main(["run", "regulation-diagonal-flip", "--set", f"scenario.controller={controller}",
                 "--out", str(tmp_path / controller), "--no-figures"])
    assert code == 0
    assert "maneuver" in capsys.readouterr().out


def test_a_vector_flip_axis_needs_the_geodesic_profile(capsys, tmp_path):
    out = tmp_path / "never-written"
    code = main(["run", "regulation-geometric", "--set", "flip.axis=vector", "--no-figures",
                 "--out", str(out)])
    assert code == 2
    assert "flip.axis = vector needs flip.profile = minimum_jerk" in capsys.readouterr().err
    assert not out.exists()  # a refused scenario creates no folder
