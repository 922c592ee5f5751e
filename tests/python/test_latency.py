"""The control-loop latency harness from Python (vpflip._core.control_step_latency).

No timing is asserted: only the keys, their order and the errors for bad input.
"""

from __future__ import annotations

import math

import pytest

from vpflip import _core

KEYS = {"steps", "p50_us", "p99_us", "p999_us", "max_us", "mean_us", "min_us"}


def _check(stats: dict, steps: int) -> None:
    assert set(stats) == KEYS
    assert stats["steps"] == steps
    values = [stats[k] for k in ("min_us", "p50_us", "p99_us", "p999_us", "max_us", "mean_us")]
    assert all(math.isfinite(v) and v >= 0.0 for v in values)
    assert stats["min_us"] <= stats["p50_us"] <= stats["p99_us"] <= stats["p999_us"] <= stats["max_us"]
    assert stats["min_us"] <= stats["mean_us"] <= stats["max_us"]


@pytest.mark.parametrize("controller", [_core.RegulationController.GEOMETRIC,
                                        _core.RegulationController.GPGV])
def test_returns_ordered_statistics_for_both_controllers(controller):
    stats = _core.control_step_latency(controller=controller, steps=1500, warmup=100)
    _check(stats, 1500)


def test_defaults_are_the_geometric_controller_unpaced():
    stats = _core.control_step_latency(steps=200, warmup=0)
    _check(stats, 200)


def test_paced_run_returns_the_same_keys():
    _check(_core.control_step_latency(steps=10, warmup=0, paced=True), 10)


@pytest.mark.parametrize("kwargs, name, value", [
    ({"steps": 0}, "steps", "0"),
    ({"steps": -3}, "steps", "-3"),
    ({"steps": 10, "warmup": -1}, "warmup", "-1"),
])
def test_bad_input_raises_value_error_naming_the_quantity(kwargs, name, value):
    with pytest.raises(ValueError, match=rf"{name} must be .*got {value}"):
        _core.control_step_latency(**kwargs)
