"""Property (hypothesis): vpflip.simulate with random valid overrides of the regulation scenarios
(controller, plant, integrator, step size, vehicle, weights, start, target, flip, effects) ends
ok with a finite log of every step, or reports a failure naming the step, its time and the
reason, with the log up to that step. Runs are short (t_final <= 0.8 s) to keep the test fast."""

from __future__ import annotations

import math
import re

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

import vpflip
from vpflip.scenario import ScenarioError

FAILURE = re.compile(r"at step (\d+) \(t = ([-+0-9.e]+) s\): (\S.*)", re.S)

finite = dict(allow_nan=False, allow_infinity=False)


def vec(n, lo, hi):
    return st.lists(st.floats(lo, hi, **finite), min_size=n, max_size=n)


@st.composite
def overrides(draw):
    dt = draw(st.sampled_from([5e-4, 1e-3, 2e-3, 5e-3]))
    t_final = draw(st.sampled_from([0.2, 0.5, 0.8]))
    o = {
        "scenario.controller": draw(st.sampled_from(["geometric", "gpgv", "so3_sdre", "lee"])),
        "simulation.plant": draw(st.sampled_from(["paper_eq7", "rigid_body", "euler"])),
        "simulation.attitude_integrator": draw(st.sampled_from(["rk4", "lie_group"])),
        "simulation.dt": dt,
        "simulation.t_final": t_final,
        "simulation.initial_euler": draw(vec(3, -0.6, 0.6)),
        "target.position": draw(vec(3, -3.0, 3.0)),
        "vehicle.mass": draw(st.floats(0.3, 0.6, **finite)),
        "weights.Q_o": draw(vec(3, 0.1, 100.0)) + draw(vec(3, 0.0, 10.0)),
        "weights.R_o": draw(vec(3, 0.1, 10.0)),
        "allocation.mode": draw(st.sampled_from(["one_step", "converged"])),
        "flip.enabled": draw(st.booleans()),
    }
    if o["flip.enabled"]:
        t1 = draw(st.floats(0.0, t_final / 2, **finite))
        o["flip.t1"], o["flip.t2"] = t1, draw(st.floats(t1 + dt, t_final, **finite))
    if draw(st.booleans()):
        o["wind.mean"] = draw(vec(3, -3.0, 3.0))
        o["sensing.position_sigma"] = draw(st.floats(0.0, 0.01, **finite))
    return o


@settings(max_examples=40)
@given(o=overrides())
def test_simulate_ends_ok_or_names_the_failing_step_and_reason(o):
    try:
        s = vpflip.load_scenario("regulation-geometric").with_overrides(**o)
    except ScenarioError as e:  # a combination the schema refuses must say which key
        assert any(k in str(e) for k in o), str(e)
        return
    try:
        r = vpflip.simulate(s)
    except ValueError as e:  # refused before the run: names what and why
        # vpflip.InvalidArgument from the core, or the sampled hover loop's check
        # (hover_loop.check_before_run), a ScenarioError naming the key to change
        named = isinstance(e, ScenarioError) and any(k in str(e) for k in o)
        assert (isinstance(e, vpflip.InvalidArgument) or named) and str(e), str(e)
        return
    steps = round(o["simulation.t_final"] / o["simulation.dt"])
    rows = r.log.rows
    if r.ok:
        assert r.message == "" and r.metrics["ok"] is True and r.metrics["failure"] is None
        assert rows == steps + 1
        for name in ("x", "R"):
            assert np.all(np.isfinite(np.asarray(r.log[name])))
        assert math.isfinite(r.metrics["final_position_error_m"])
        return
    m = FAILURE.search(r.message)
    assert m, r.message  # the step, its time and the reason
    step, t = int(m.group(1)), float(m.group(2))
    assert 0 <= step <= steps
    assert abs(t - step * o["simulation.dt"]) <= 1e-5 * max(t, o["simulation.dt"])  # printed to 6 digits
    assert r.metrics["ok"] is False and r.metrics["failure"] == r.message
    assert rows <= step + 1  # the log up to the failure, no row after it
