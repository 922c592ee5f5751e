"""The checks before a regulation run (vpflip/hover_loop.py): the attitude loop at hover sampled
every control period, and the flip schedule's settling time."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from vpflip import hover_loop
from vpflip.cli import main
from vpflip.core_config import build
from vpflip.hover_loop import FlipScheduleWarning, check_before_run
from vpflip.scenario import ScenarioError, load_scenario


def scenario(**overrides):
    return load_scenario("regulation-geometric").with_overrides(**overrides)


def loop_for(**overrides):
    s = scenario(**overrides)
    return hover_loop.attitude_loop_at_hover(s, build(s).params)


def check(**overrides):
    s = scenario(**overrides)
    return check_before_run(s, build(s).params)


def held_command_monodromy(A, B, K, T, substeps=200):
    """x_k -> x_{k+1} of the loop by RK4 in `substeps` steps with u = -K x_k held: independent of
    the matrix exponential the check uses."""
    n = A.shape[0]
    M = np.zeros((n, n))
    h = T / substeps
    for j in range(n):
        x0 = np.eye(n)[:, j]
        u = -K @ x0
        f = lambda x: A @ x + B @ u  # noqa: E731
        x = x0.copy()
        for _ in range(substeps):
            k1 = f(x)
            k2 = f(x + h / 2 * k1)
            k3 = f(x + h / 2 * k2)
            k4 = f(x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        M[:, j] = x
    return M


def test_paper_scenario_is_stable_with_a_wide_margin():
    loop = loop_for()
    assert loop.stable and loop.period == 1e-3
    assert loop.max_period > 10 * loop.period
    # dt = 0.05 s is inside the bound: such a run starts and stops when RK4 leaves SO(3), with a
    # message naming dt (test_cli_run.py).
    assert loop.max_period > 0.05
    assert np.all(loop.poles.real < 0)


def test_sampled_radius_matches_an_independent_integration_of_the_held_command():
    import vpflip

    s = load_scenario("regulation-geometric")
    A, B = vpflip.attitude_sdc(vpflip.QuadrotorParams.paper(), [0, 0, 0], [0, 0, 0])
    Q, R = np.diag(s["weights"]["Q_o"]), np.diag(s["weights"]["R_o"])
    K = np.linalg.solve(R, B.T @ vpflip.care(A, B, Q, R))
    for T in (1e-3, 0.05, 0.2):
        radius = hover_loop._sampled_radius(A, B, K, T)
        direct = np.max(np.abs(np.linalg.eigvals(held_command_monodromy(A, B, K, T))))
        assert radius == pytest.approx(direct, rel=1e-9), T


def test_max_period_is_the_stability_boundary():
    loop = loop_for()
    assert check(**{"simulation.dt": 0.98 * loop.max_period}).stable
    with pytest.raises(ScenarioError, match="simulation.dt"):
        check(**{"simulation.dt": 1.03 * loop.max_period})


@pytest.mark.parametrize("key,value,named", [
    ("simulation.dt", 0.12, "simulation.dt = 0.12 s is too long for the attitude loop at hover"),
    ("weights.Q_o", [1e12, 1e12, 1e12, 0, 0, 0], "simulation.dt = 0.001 s is too long"),
])
def test_unstable_sampled_loop_is_refused_before_the_run(tmp_path, capsys, key, value, named):
    arg = f"{key}={value}".replace(" ", "")
    assert main(["run", "regulation-geometric", "--set", arg, "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err
    assert named in err and "the period must be below" in err and "spectral radius" in err
    assert not any((tmp_path / "x").glob("*"))  # nothing ran, nothing written


def test_control_period_is_the_period_checked():
    loop = loop_for()
    dt = 1e-3
    period = dt * np.ceil(1.2 * loop.max_period / dt)
    with pytest.raises(ScenarioError, match="simulation.control_period"):
        check(**{"simulation.control_period": period})
    # Lee's controller has its own gains: not this check's.
    assert check(**{"simulation.control_period": period, "scenario.controller": "lee"}) is None


def test_flip_ending_inside_the_settling_time_warns_and_the_default_does_not():
    settle = loop_for().settling_time
    with warnings.catch_warnings():
        warnings.simplefilter("error", FlipScheduleWarning)
        check()  # t2 = 2 s, t_final = 6 s
    with pytest.warns(FlipScheduleWarning, match="less than the attitude loop's settling time"):
        check(**{"simulation.t_final": 2.0 + 0.5 * settle})


def test_sampled_radius_matches_the_matrix_exponential_with_and_without_a_nilpotent_a():
    import scipy.linalg

    loop = loop_for()
    rng = np.random.default_rng(3)
    A_damped = loop.A.copy()
    A_damped[3:, 3:] = rng.normal(size=(3, 3))  # A^2 != 0: the expm branch
    for A in (loop.A, A_damped):
        for T in (1e-3, 0.02, 0.3):
            n, m = loop.B.shape
            M = np.zeros((n + m, n + m))
            M[:n, :n], M[:n, n:] = A, loop.B
            E = scipy.linalg.expm(M * T)
            want = np.max(np.abs(np.linalg.eigvals(E[:n, :n] - E[:n, n:] @ loop.K)))
            assert hover_loop._sampled_radius(A, loop.B, loop.K, T) == pytest.approx(want, rel=1e-12)
