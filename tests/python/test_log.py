"""The log as typed plain data: the core's field list, the state slots from StateIndex, a
metrics-only run with the same figures."""

from __future__ import annotations

import numpy as np
import pytest

import vpflip
from vpflip.scenario import load_scenario
from vpflip.state import EULER, POSITION, RATES, VELOCITY


@pytest.fixture(scope="module")
def short_run():
    return vpflip.simulate(load_scenario("regulation-geometric").with_overrides(**{"simulation.t_final": 2.5}))


def test_the_log_has_the_cores_fields_and_the_named_state_slots(short_run):
    log = short_run.log
    assert isinstance(log, vpflip.Log)
    assert [f["name"] for f in vpflip.LOG_FIELDS if f["presence"] == "always"] == list(log)
    x = log["x"]
    assert log.rows == x.shape[0] == 2501
    np.testing.assert_array_equal(log.position, x[:, POSITION])
    np.testing.assert_array_equal(log.euler, x[:, EULER])
    np.testing.assert_array_equal(log.velocity, x[:, VELOCITY])
    np.testing.assert_array_equal(log.rates, x[:, RATES])
    np.testing.assert_array_equal(log.rotations[7], log["R"][7].reshape(3, 3))
    assert log.x is log["x"] and not log.has_reference
    assert log["saturated"].dtype == bool and log["care_status"].dtype == np.int32
    with pytest.raises(AttributeError, match="no field 'nope'"):
        log.nope


def test_the_state_slots_are_the_cores():
    S = vpflip.StateIndex
    assert (POSITION.start, EULER.start, VELOCITY.start, RATES.start) == (S.X, S.PHI, S.DX, S.DPHI)
    assert RATES.stop == vpflip.STATE_DIM


def test_a_metrics_only_run_keeps_no_log_and_has_the_same_metrics(short_run):
    s = short_run.scenario
    bare = vpflip.simulate(s, record_log=False)
    assert bare.log is None and bare.ok
    for k, v in short_run.metrics.items():
        if k != "wall_time_s":
            assert bare.metrics[k] == v, k
    with pytest.raises(ValueError, match="kept no log"):
        bare.states
