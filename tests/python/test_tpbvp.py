"""The optimal flip trajectory of paper section 4 (TPBVP): model, optimality, variants, errors.

Solved problems are shared by module-scoped fixtures; the derivation cache lives in a temporary
folder (derived once for this module).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp, trapezoid

import vpflip
from vpflip.tpbvp import _cache, _symbolic
from vpflip.tpbvp.solver import _System

PAPER_END = np.array([-3.0, 2.0, 1.0])


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("vpflip-cache")


@pytest.fixture(scope="module")
def compiled(cache_dir: Path) -> _cache.CompiledSystem:
    return _cache.load_compiled_system(cache_dir=cache_dir)


@pytest.fixture(scope="module")
def paper(cache_dir: Path, compiled: _cache.CompiledSystem) -> vpflip.FlipTrajectory:
    return vpflip.solve_flip_trajectory(cache_dir=cache_dir)


@pytest.fixture(scope="module")
def params() -> vpflip.QuadrotorParams:
    return vpflip.QuadrotorParams.paper()


def _param_vector(p: vpflip.QuadrotorParams) -> np.ndarray:
    return np.concatenate([[p.mass, p.gravity], p.drag, p.inertia])


def _thrust_eq40(p: vpflip.QuadrotorParams, x: np.ndarray, U: np.ndarray) -> float:
    r3 = vpflip.so3.from_euler_zyx(phi=x[3], theta=x[4], psi=x[5])[:, 2]
    return float(p.mass * r3 @ (U + np.array([0.0, 0.0, p.gravity])))


def _random_states(rng: np.random.Generator, n: int) -> np.ndarray:
    x = rng.uniform(-1.0, 1.0, size=(n, 12)) * np.array([5, 5, 5, 4, 1.3, 4, 3, 3, 3, 5, 5, 5])
    return x


# -- the model is the core's ------------------------------------------------------------------------
def test_symbolic_dynamics_match_the_core_model_at_random_states(compiled, params):
    """f(x) + B(x) u of the derivation equals vpflip.EulerModel.rhs with T_B by eq. 40."""
    rng = np.random.default_rng(7)
    model = vpflip.EulerModel(params)
    p = _param_vector(params)
    for x in _random_states(rng, 40):
        u = rng.normal(size=6) * np.array([3, 3, 3, 0.05, 0.05, 0.05])
        y = np.concatenate([x, rng.normal(size=12)])
        (F,) = compiled.ode(y[:, None], u[:, None], p)
        wrench = np.concatenate([[_thrust_eq40(params, x, u[:3])], u[3:]])
        core = model.rhs(x=x, wrench=wrench)
        np.testing.assert_allclose(F[:12, 0], core, rtol=1e-10, atol=1e-10 * (1 + np.abs(core).max()))


def test_symbolic_J_and_C_are_the_cores(params):
    """J = W^T I W and Luukkonen's C in the derivation equal vpflip.euler_inertia_matrix/coriolis_matrix."""
    mdl = _symbolic.build_model()
    args = list(mdl.x[3:6]) + list(mdl.x[9:12]) + list(mdl.p)
    J = sp.lambdify(args, mdl.J, "numpy")
    C = sp.lambdify(args, mdl.C, "numpy")
    rng = np.random.default_rng(3)
    p = _param_vector(params)
    for x in _random_states(rng, 25):
        a = list(x[3:6]) + list(x[9:12]) + list(p)
        np.testing.assert_allclose(J(*a), vpflip.euler_inertia_matrix(params=params, euler=x[3:6]),
                                   rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(C(*a), vpflip.coriolis_matrix(params=params, euler=x[3:6],
                                                                 euler_rate=x[9:12]),
                                   rtol=1e-12, atol=1e-14)


def test_analytic_jacobian_matches_finite_differences(compiled):
    problem = vpflip.FlipProblem()
    system = _System(compiled, problem, problem.x0, problem.xf)
    rng = np.random.default_rng(11)
    y = np.concatenate([_random_states(rng, 3).T, rng.normal(size=(12, 3))], axis=0)
    J = system.fun_jac(np.zeros(3), y)
    h = 1e-6
    fd = np.empty_like(J)
    for j in range(24):
        dy = np.zeros((24, 1))
        dy[j] = h
        fd[:, j, :] = (system.fun(None, y + dy) - system.fun(None, y - dy)) / (2 * h)
    scale = np.abs(J).max()
    assert np.abs(J - fd).max() <= 1e-6 * scale


# -- the paper's problem -------------------------------------------------------------------------------
def test_paper_problem_converges(paper):
    st = paper.stats
    assert st.success and st.status == 0
    assert st.max_residual <= st.tol == 1e-4
    assert st.nodes >= 10 and st.iterations >= 1 and st.wall_time_s > 0
    assert math.isfinite(paper.cost) and paper.cost > 0


def test_boundary_conditions_met_to_1e_9(paper):
    x0, xf = paper.states(0.0), paper.states(paper.tf)
    np.testing.assert_allclose(x0, np.zeros(12), rtol=0, atol=1e-9)
    expected = np.zeros(12)
    expected[:3], expected[3] = PAPER_END, math.pi
    np.testing.assert_allclose(xf, expected, rtol=0, atol=1e-9)
    assert paper.stats.max_bc_residual <= 1e-9


def test_path_flips_to_roll_pi_and_arrives_at_rest_at_target(paper):
    t = np.linspace(0.0, paper.tf, 601)
    x = paper.states(t)
    phi = x[:, 3]
    # the roll angle crosses pi/2: the vehicle is upside down after it (thrust axis down)
    t_cross = t[np.argmax(phi > math.pi / 2)]
    assert 0.0 < t_cross < paper.tf
    r3z = np.cos(x[:, 3]) * np.cos(x[:, 4])
    assert r3z[0] == pytest.approx(1.0) and r3z[-1] == pytest.approx(-1.0, abs=1e-9)
    assert np.abs(x[:, 4]).max() < 1.0  # far from the pitch singularity
    np.testing.assert_allclose(x[-1, :3], PAPER_END, atol=1e-9)
    np.testing.assert_allclose(x[-1, 6:], 0.0, atol=1e-9)
    # the thrust changes sign during the flip (variable pitch) and ends pushing "down" (inverted)
    T = paper.thrust(t)
    assert T.max() > 0 > T.min()


def test_dH_du_vanishes_along_solution_with_the_core_model(paper, params):
    """Eq. 34 by central differences of H = 1/2 (u'Ru + x'Qx) + lambda' f_core(x, T_B(u), tau)."""
    model = vpflip.EulerModel(params)
    Q, R = paper.problem.Q, paper.problem.R

    def H(x, lam, u):
        w = np.concatenate([[_thrust_eq40(params, x, u[:3])], u[3:]])
        return 0.5 * (u @ R @ u + x @ Q @ x) + lam @ model.rhs(x=x, wrench=w)

    worst = 0.0
    for t in np.linspace(0.0, paper.tf, 41):
        x, lam, u = paper.states(t), paper.costates(t), paper.controls(t)
        h = 1e-3  # H is quadratic in u: central differences are exact up to round-off
        g = np.array([(H(x, lam, u + h * e) - H(x, lam, u - h * e)) / (2 * h) for e in np.eye(6)])
        worst = max(worst, np.abs(g).max() / (1.0 + np.abs(R @ u).max()))
    assert worst <= 1e-7


def test_costate_equation_36_agrees_with_the_core_model_at_the_mesh(paper, params):
    """At the collocation nodes lambdadot (of the interpolant) = -dH/dx, by differences of the core."""
    model = vpflip.EulerModel(params)
    Q = paper.problem.Q
    dlam = paper._sol.sol.derivative()  # solve_bvp's interpolant is C1 with y' = f at the nodes
    worst = 0.0
    for t in paper.mesh[:: max(1, paper.mesh.size // 40)]:
        x, lam, u = paper.states(t), paper.costates(t), paper.controls(t)

        def H(xx):
            w = np.concatenate([[_thrust_eq40(params, xx, u[:3])], u[3:]])
            return 0.5 * xx @ Q @ xx + lam @ model.rhs(x=xx, wrench=w)

        h = 1e-6
        grad = np.array([(H(x + h * e) - H(x - h * e)) / (2 * h) for e in np.eye(12)])
        lamdot = dlam(t)[12:]
        worst = max(worst, np.abs(lamdot + grad).max() / (1.0 + np.abs(grad).max()))
    assert worst <= 1e-5


def test_forward_integration_of_the_core_model_reproduces_the_states(paper, params):
    """Eq. 6 (C++ core) from x(0) with the optimal open-loop (T_B by eq. 40, tau_B): <= 1e-3 m, rad."""
    model = vpflip.EulerModel(params)
    sol = solve_ivp(lambda t, x: model.rhs(x=x, wrench=paper.wrench(t)), (0.0, paper.tf),
                    paper.states(0.0), method="DOP853", rtol=1e-10, atol=1e-10, dense_output=True)
    assert sol.success
    t = np.linspace(0.0, paper.tf, 601)
    err = np.abs(sol.sol(t).T - paper.states(t))
    assert err[:, :6].max() <= 1e-3


def test_hamiltonian_is_constant_along_the_solution(paper):
    """The problem is autonomous with free co-states at fixed tf: H_o is a first integral."""
    H = paper.hamiltonian(np.linspace(0.0, paper.tf, 301))
    assert np.ptp(H) <= 1e-3 * (1.0 + np.abs(H).max())


def test_cost_matches_an_independent_quadrature(paper):
    t = np.union1d(np.linspace(0.0, paper.tf, 20001), paper.mesh)
    x, u = paper.states(t), paper.controls(t)
    L = 0.5 * (np.einsum("ni,ij,nj->n", u, paper.problem.R, u)
               + np.einsum("ni,ij,nj->n", x, paper.problem.Q, x))
    assert paper.cost == pytest.approx(trapezoid(L, t), rel=1e-4)


def test_thrust_is_eq_40_of_the_planned_state_and_controls(paper, params):
    for t in (0.0, 0.7, 1.5, 2.9, paper.tf):
        assert paper.thrust(t) == pytest.approx(
            _thrust_eq40(params, paper.states(t), paper.controls(t)[:3]), rel=1e-12, abs=1e-12)
    w = paper.wrench([0.5, 1.0])
    assert w.shape == (2, 4)
    np.testing.assert_allclose(w[:, 1:], paper.controls([0.5, 1.0])[:, 3:])


def test_evaluation_shapes_for_scalar_and_array_times(paper):
    assert paper.states(1.0).shape == (12,)
    assert paper.states([0.0, 1.0, 2.0]).shape == (3, 12)
    assert paper.costates(np.array([0.5, 1.5])).shape == (2, 12)
    assert paper.controls(0.3).shape == (6,)
    assert isinstance(paper.thrust(0.3), float)
    assert paper.thrust(np.linspace(0, 3, 5)).shape == (5,)
    with pytest.raises(ValueError, match="t must lie in"):
        paper.states(3.5)
    with pytest.raises(ValueError, match="finite"):
        paper.states(float("nan"))


def test_to_csv_writes_a_header_row_and_refuses_to_overwrite(paper, tmp_path):
    path = paper.to_csv(tmp_path / "traj.csv", dt=0.01)
    lines = path.read_text().splitlines()
    header = lines[0].split(",")
    assert header[:13] == ["t", *vpflip.STATE_NAMES]
    for col in ("U1", "U2", "U3", "T", "tau_phi", "tau_theta", "tau_psi", "lambda_x", "lambda_dpsi"):
        assert col in header
    assert len(lines) == 1 + 301
    last = np.array(lines[-1].split(","), dtype=float)
    assert last[0] == pytest.approx(3.0)
    np.testing.assert_allclose(last[1:4], PAPER_END, atol=1e-9)
    with pytest.raises(FileExistsError):
        paper.to_csv(path)
    paper.to_csv(path, dt=0.1, overwrite=True)
    assert len(path.read_text().splitlines()) == 1 + 31


def test_summary_reports_readings_and_solver_statistics(paper):
    s = paper.summary()
    assert s["problem"]["readings"] == {
        "tpbvp_control_weight": "identity_6", "tpbvp_boundary_conditions": "states_fixed",
        "tpbvp_running_cost": "absolute", "tpbvp_thrust": "eq39_last_row",
        "tpbvp_controls": "U_and_tau_6"}
    assert set(vpflip.tpbvp.READINGS) == set(s["problem"]["readings"])
    assert s["solver"]["nodes"] == paper.stats.nodes
    assert s["final_position_error_m"] <= 1e-9


# -- variants -------------------------------------------------------------------------------------------
VARIANTS = {
    "flip_2pi": dict(flip_angle=2 * math.pi),
    "tf_2s": dict(tf=2.0),
    "tf_4s": dict(tf=4.0),
    "tf_5s": dict(tf=5.0),
    "other_endpoints": dict(start_position=(1.0, -1.0, 2.0), start_euler=(0.0, 0.0, 0.5),
                            end_position=(4.0, 3.0, 0.0), end_euler=(0.0, 0.0, 1.0)),
    "negative_flip": dict(flip_angle=-math.pi),
    "pitch_flip_short_of_the_singularity": dict(flip_axis="pitch", flip_angle=1.2),
    "deviation_from_target_cost": dict(running_cost="deviation_from_target"),
}


@pytest.fixture(scope="module")
def variants(cache_dir, compiled) -> dict[str, vpflip.FlipTrajectory]:
    return {k: vpflip.solve_flip_trajectory(cache_dir=cache_dir, **v) for k, v in VARIANTS.items()}


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_variant_solves_and_meets_its_boundary_conditions(variants, name):
    traj = variants[name]
    assert traj.stats.success and traj.stats.max_residual <= 1e-4
    p = traj.problem
    np.testing.assert_allclose(traj.states(0.0), p.x0, atol=1e-9)
    np.testing.assert_allclose(traj.states(p.tf), p.xf, atol=1e-9)
    x = traj.states(traj.mesh)
    assert np.abs(np.cos(x[:, 4])).min() > 0.05  # stayed clear of the Euler singularity


def test_variants_reach_their_final_attitudes(variants):
    assert variants["flip_2pi"].states(3.0)[3] == pytest.approx(2 * math.pi, abs=1e-9)
    assert variants["negative_flip"].states(3.0)[3] == pytest.approx(-math.pi, abs=1e-9)
    assert variants["pitch_flip_short_of_the_singularity"].states(3.0)[4] == pytest.approx(1.2)
    assert variants["tf_5s"].tf == 5.0 and variants["tf_2s"].tf == 2.0
    # a shorter flip costs more
    assert variants["tf_2s"].cost > variants["tf_5s"].cost


def test_deviation_reading_changes_the_cost_functional(paper, variants):
    dev = variants["deviation_from_target_cost"]
    assert dev.problem.readings["tpbvp_running_cost"] == "deviation_from_target"
    assert dev.cost != pytest.approx(paper.cost, rel=1e-3)


def test_pitch_flip_through_the_euler_singularity_fails_with_the_reason(cache_dir):
    with pytest.raises(vpflip.EulerSingularityError) as info:
        vpflip.solve_flip_trajectory(flip_axis="pitch", cache_dir=cache_dir)
    msg = str(info.value)
    assert "theta" in msg and "singular" in msg and "eq. 6" in msg
    assert isinstance(info.value, ValueError)


def test_non_convergence_raises_a_solver_error_with_the_residual(cache_dir):
    with pytest.raises(vpflip.TrajectorySolverError) as info:
        vpflip.solve_flip_trajectory(max_nodes=30, continuation=False, cache_dir=cache_dir)
    err = info.value
    assert isinstance(err, vpflip.SolverError) and isinstance(err, RuntimeError)
    assert "max relative residual" in str(err) and "node limit" in str(err)
    assert err.max_residual > 1e-4 or math.isnan(err.max_residual)
    assert not err.stats.success


# -- bad input ----------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, words", [
    (dict(tf=0.0), ["tf", "0.0"]),
    (dict(tf=-1.0), ["tf", "-1.0"]),
    (dict(tf=float("nan")), ["tf", "nan"]),
    (dict(tf=float("inf")), ["tf", "inf"]),
    (dict(start_position=(0.0, float("nan"), 0.0)), ["start_position[1]", "nan"]),
    (dict(end_position=(float("nan"), 2.0, 1.0)), ["end_position[0]", "nan"]),
    (dict(end_euler=(0.0, 0.0, float("inf"))), ["end_euler[2]", "inf"]),
    (dict(start_euler=(0.0, 0.0)), ["start_euler", "shape"]),
    (dict(flip_angle=float("nan")), ["flip_angle", "nan"]),
    (dict(flip_axis="yaw"), ["flip_axis", "yaw"]),
    (dict(R=np.diag([1, 1, 1, 0, 1, 1])), ["R", "positive definite", "0"]),
    (dict(R=-np.eye(6)), ["R", "positive definite", "-1"]),
    (dict(R=[1, 1, 1, 0, 1, 1, 1]), ["R", "(6,)"]),
    (dict(R=np.triu(np.ones((6, 6)))), ["R", "symmetric"]),
    (dict(Q=-np.eye(12)), ["Q", "semi-definite"]),
    (dict(running_cost="terminal"), ["running_cost", "terminal"]),
])
def test_bad_input_raises_value_error_naming_the_value(kwargs, words, cache_dir):
    with pytest.raises(ValueError) as info:
        vpflip.solve_flip_trajectory(cache_dir=cache_dir, **kwargs)
    for w in words:
        assert w in str(info.value)


@pytest.mark.parametrize("kwargs", [dict(tol=0.0), dict(tol=2.0), dict(max_nodes=5)])
def test_bad_solver_options_raise_value_error(kwargs, cache_dir):
    with pytest.raises(ValueError, match=next(iter(kwargs))):
        vpflip.solve_flip_trajectory(cache_dir=cache_dir, **kwargs)


def test_paper_boundary_conditions_as_printed_are_rejected_with_the_reason():
    with pytest.raises(ValueError, match="48 conditions"):
        vpflip.FlipProblem(boundary_conditions="paper_x_equals_lambda")


def test_problem_defaults_are_section_6_1():
    p = vpflip.FlipProblem()
    assert p.tf == 3.0
    np.testing.assert_array_equal(p.x0, np.zeros(12))
    np.testing.assert_allclose(p.xf[:6], [-3, 2, 1, math.pi, 0, 0])
    np.testing.assert_array_equal(np.diag(p.Q), [1.0] * 9 + [10.0] * 3)
    np.testing.assert_array_equal(p.R, np.eye(6))
    assert p.replace(tf=2.0).tf == 2.0 and p.tf == 3.0


# -- the derivation cache ------------------------------------------------------------------------------
def test_cache_is_reused_from_disk_without_deriving_again(cache_dir, compiled, monkeypatch):
    assert compiled.path is not None and compiled.path.exists()
    assert compiled.path.parent == cache_dir
    monkeypatch.setattr(_symbolic, "generate_source",
                        lambda key: pytest.fail("derived again although cached"))
    again = _cache.load_compiled_system(cache_dir=cache_dir, use_memory=False)
    assert again.source == "disk" and again.derivation_time_s == 0.0
    assert _cache.load_compiled_system(cache_dir=cache_dir).source == "memory"


def test_corrupt_cache_entry_is_detected_and_rebuilt(cache_dir, compiled, monkeypatch, tmp_path):
    good = compiled.path.read_text()
    body = good.partition("\n")[2]
    calls = []

    def fake_generate(key):  # the real derivation takes seconds; its output is known
        calls.append(key)
        return body

    monkeypatch.setattr(_symbolic, "generate_source", fake_generate)
    for damage in (lambda s: s[: len(s) // 2], lambda s: s.replace("numpy.cos", "numpy.sin", 1),
                   lambda s: "garbage"):
        folder = tmp_path / f"c{len(calls)}"
        folder.mkdir()
        entry = folder / compiled.path.name
        entry.write_text(damage(good))
        loaded = _cache.load_compiled_system(cache_dir=folder, use_memory=False)
        assert loaded.source == "derived"
        assert entry.read_text() == good  # rewritten
        (s,) = loaded.control_input(np.ones((24, 1)), np.ones(8))
        assert s.shape == (6, 1)
    assert len(calls) == 3


def test_cache_folder_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("VPFLIP_CACHE_DIR", str(tmp_path / "a"))
    assert _cache.default_cache_dir() == tmp_path / "a"
    monkeypatch.delenv("VPFLIP_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert _cache.default_cache_dir() == tmp_path / "xdg" / "vpflip"


def test_cache_key_depends_on_the_sympy_version_not_on_parameters(monkeypatch):
    key = _cache.cache_key()
    assert key == _cache.cache_key()
    monkeypatch.setattr(sp, "__version__", sp.__version__ + ".post-test")
    assert _cache.cache_key() != key


def test_solution_with_other_parameters_reuses_the_same_cache(cache_dir, compiled, paper):
    heavy = vpflip.QuadrotorParams(mass=0.6)
    traj = vpflip.solve_flip_trajectory(params=heavy, cache_dir=cache_dir)
    assert traj.stats.cache == "memory" and traj.stats.success
    assert traj.problem.params.mass == 0.6
    assert traj.thrust(0.0) != pytest.approx(paper.thrust(0.0))


def test_public_names_are_exported():
    for name in ("solve_flip_trajectory", "FlipProblem", "FlipTrajectory", "TrajectorySolverError",
                 "EulerSingularityError"):
        assert name in vpflip.__all__ and hasattr(vpflip, name)
    assert issubclass(vpflip.TrajectorySolverError, vpflip.SolverError)


def test_the_generated_source_is_the_same_whatever_the_hash_seed():
    # Sets of sympy symbols iterate in hash order; the derivation must not depend on it, or the
    # tracking run's numbers would depend on the process that filled the cache (found and fixed
    # with the golden test).
    import hashlib
    import os
    import subprocess
    import sys

    code = ("import hashlib\nfrom vpflip.tpbvp import _symbolic\n"
            "print(hashlib.sha256(_symbolic.generate_source('k').encode()).hexdigest())")
    digests = set()
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                           timeout=300, check=True)
        digests.add(r.stdout.strip())
    assert len(digests) == 1, digests
