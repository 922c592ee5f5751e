"""The compiled CARE solver (eqs. 26-27) checked two ways: its residual, and SciPy.

``vpflip.care(A, B, Q, R)`` takes any n <= 12 states and 1 <= m <= n inputs; the controllers'
size (6 states, 3 inputs) goes to the fixed-size solver they use. The benchmark collection
(CAREX) against SciPy is in test_care_carex.py.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import vpflip

PARAMS = vpflip.QuadrotorParams.paper()
PAPER_Q = np.diag([1.0, 1, 1, 0, 0, 0])  # Q_o of section 6-2


def residual_long_double(A, B, Q, R, X):
    """Relative residual of eq. 27 in extended precision (independent of the solver):
    ||A^T X + X A - X G X + Q|| / (||A^T X|| + ||X A|| + ||X G X|| + ||Q||)."""
    assert np.count_nonzero(R - np.diag(np.diag(R))) == 0, "expects a diagonal R"
    A, B, Q, R, X = (np.asarray(M, dtype=np.longdouble) for M in (A, B, Q, R, X))
    G = B @ np.diag(1 / np.diag(R)) @ B.T
    AtX, XA, XGX = A.T @ X, X @ A, X @ G @ X
    norm = lambda M: np.sqrt(np.sum(M * M))  # noqa: E731
    return float(norm(AtX + XA - XGX + Q) / (norm(AtX) + norm(XA) + norm(XGX) + norm(Q)))


def random_attitude_systems(n, seed):
    """Eq. 23 at random attitudes and rates (|theta| <= 1.3 rad keeps clear of the Euler
    singularity) with diagonal weights log-uniform in [1e-2, 1e4]; every fourth system uses the
    paper's Q_o = diag(1,1,1,0,0,0), every fourth leaves the rates unweighted."""
    rng = np.random.default_rng(seed)
    for i in range(n):
        euler = [rng.uniform(-np.pi, np.pi), rng.uniform(-1.3, 1.3), rng.uniform(-np.pi, np.pi)]
        rates = rng.uniform(-10, 10, 3)
        A, B = vpflip.attitude_sdc(PARAMS, euler, rates)
        q = 10 ** rng.uniform(-2, 4, 6)
        if i % 4 == 0:
            Q = PAPER_Q.copy()
        else:
            if i % 4 == 1:
                q[3:] = 0
            Q = np.diag(q)
        R = np.diag(10 ** rng.uniform(-2, 4, 3))
        yield A, B, Q, R


def test_random_attitude_systems_agree_with_scipy_and_have_small_residual():
    worst_residual = worst_deviation = 0.0
    count = 0
    for A, B, Q, R in random_attitude_systems(1200, seed=2024):
        X = vpflip.care(A, B, Q, R)
        X_scipy = scipy.linalg.solve_continuous_are(A, B, Q, R)
        worst_residual = max(worst_residual, residual_long_double(A, B, Q, R, X))
        worst_deviation = max(
            worst_deviation, np.linalg.norm(X - X_scipy) / np.linalg.norm(X_scipy)
        )
        K = np.linalg.solve(R, B.T @ X)
        assert np.linalg.eigvals(A - B @ K).real.max() < 0
        assert np.allclose(X, X.T, rtol=0, atol=1e-14 * np.linalg.norm(X))
        count += 1
    assert count >= 1000
    print(f"worst residual {worst_residual:.3g}, worst deviation from SciPy {worst_deviation:.3g}")
    assert worst_residual <= 1e-9
    assert worst_deviation <= 1e-8


@pytest.mark.parametrize("drag", list(vpflip.TranslationDragReading.__members__.values()))
@pytest.mark.parametrize("inp", list(vpflip.TranslationInputReading.__members__.values()))
@pytest.mark.parametrize("q, r", [(5.0, 1.0), (1e-2, 1e4), (1e4, 1e-2)])
def test_translation_pair_agrees_with_scipy(drag, inp, q, r):
    A, B = vpflip.translation_sdc(PARAMS, drag, inp)
    Q, R = q * np.eye(6), r * np.eye(3)
    X = vpflip.care(A, B, Q, R)
    X_scipy = scipy.linalg.solve_continuous_are(A, B, Q, R)
    assert np.linalg.norm(X - X_scipy) / np.linalg.norm(X_scipy) <= 1e-8
    assert residual_long_double(A, B, Q, R, X) <= 1e-9


def test_solver_class_reports_and_warm_starts():
    solver = vpflip.CareSolver()
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    R = np.eye(3)
    assert solver.solve(A, B, PAPER_Q, R) == vpflip.CareStatus.OK
    assert solver.ok and solver.has_solution
    assert not solver.report.warm_started
    A2, B2 = vpflip.attitude_sdc(PARAMS, [0.301, 0.2, 0.1], [1.01, 0.0, 0.0])
    assert solver.solve(A2, B2, PAPER_Q, R) == vpflip.CareStatus.OK
    report = solver.report
    assert report.warm_started and report.method == vpflip.CareMethod.NEWTON_KLEINMAN
    assert report.residual <= 1e-10
    X = solver.X
    assert X.shape == (6, 6) and solver.K.shape == (3, 6)
    np.testing.assert_allclose(solver.K, np.linalg.solve(R, B2.T @ X), rtol=1e-12, atol=1e-12)
    cold = vpflip.care(A2, B2, PAPER_Q, R, options=vpflip.CareOptions(method=vpflip.CareMethod.SIGN))
    assert np.linalg.norm(X - cold) / np.linalg.norm(cold) <= 1e-11


def test_failure_keeps_the_last_good_solution():
    solver = vpflip.CareSolver()
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    assert solver.solve(A, B, PAPER_Q, np.eye(3)) == vpflip.CareStatus.OK
    X = solver.X
    bad = A.copy()
    bad[0, 3] = np.nan
    assert solver.solve(bad, B, PAPER_Q, np.eye(3)) == vpflip.CareStatus.NON_FINITE_INPUT
    assert solver.report.quantity == "A" and (solver.report.row, solver.report.col) == (0, 3)
    assert not solver.ok and solver.has_solution
    np.testing.assert_array_equal(solver.X, X)


def test_a_candidate_above_the_residual_tolerance_is_refused_with_its_residual():
    # Warm Newton told to stop at a relative residual of 0.5 hands back a candidate the final
    # check (residual_tolerance = 1e-10) must refuse: nothing above the tolerance passes as OK.
    solver = vpflip.CareSolver()
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    assert solver.solve(A, B, PAPER_Q, np.eye(3)) == vpflip.CareStatus.OK
    X = solver.X
    solver.set_options(vpflip.CareOptions(method=vpflip.CareMethod.NEWTON_KLEINMAN, refine_tolerance=0.5))
    A2, B2 = vpflip.attitude_sdc(PARAMS, [0.35, 0.2, 0.1], [1.5, 0.0, 0.0])
    assert solver.solve(A2, B2, PAPER_Q, np.eye(3)) == vpflip.CareStatus.RESIDUAL_TOO_LARGE
    assert 1e-10 < solver.report.residual <= 0.5
    assert not solver.ok and solver.has_solution
    np.testing.assert_array_equal(solver.X, X)  # the last good solution is kept
    assert "residual exceeds the tolerance" in vpflip.care_status_message(vpflip.CareStatus.RESIDUAL_TOO_LARGE)


def test_nan_input_raises_value_error_naming_the_quantity():
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    Q = PAPER_Q.copy()
    Q[2, 2] = np.nan
    with pytest.raises(ValueError, match=r"Q must be finite, got nan at \(2, 2\)"):
        vpflip.care(A, B, Q, np.eye(3))
    with pytest.raises(vpflip.InvalidArgument):
        B_inf = B.copy()
        B_inf[3, 0] = np.inf
        vpflip.care(A, B_inf, PAPER_Q, np.eye(3))


def test_non_positive_definite_r_raises_value_error():
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="R must be symmetric positive definite.*-0.5"):
        vpflip.care(A, B, PAPER_Q, np.diag([1.0, -0.5, 1.0]))
    with pytest.raises(ValueError, match="R must be symmetric positive definite"):
        vpflip.care(A, B, PAPER_Q, np.zeros((3, 3)))


def test_asymmetric_q_raises_value_error_naming_the_entry():
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    Q = PAPER_Q.copy()
    Q[0, 4] = 0.25
    with pytest.raises(ValueError, match=r"Q must be symmetric.*asymmetry 0.25 at \(0, 4\)"):
        vpflip.care(A, B, Q, np.eye(3))


def test_indefinite_q_is_solved_like_scipy():
    # A small negative weight on a rate keeps the Hamiltonian's dichotomy: the stabilizing
    # solution exists, is indefinite-weighted, and SciPy finds the same one.
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    Q = np.diag([1.0, 1, 1, -1e-3, 0, 0])
    X = vpflip.care(A, B, Q, np.eye(3))
    X_ref = scipy.linalg.solve_continuous_are(A, B, Q, np.eye(3))
    assert np.linalg.norm(X - X_ref) < 1e-9 * np.linalg.norm(X_ref)
    assert np.max(np.linalg.eigvals(A - B @ B.T @ X).real) < 0


def test_non_stabilizable_pair_raises_solver_error():
    # Attitude at rest without the yaw torque: yaw is an uncontrollable double integrator.
    A, B = vpflip.attitude_sdc(PARAMS, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    B = B.copy()
    B[:, 2] = 0
    with pytest.raises(RuntimeError, match="not stabilizable"):
        vpflip.care(A, B, PAPER_Q, np.eye(3))
    solver = vpflip.CareSolver()
    assert solver.solve(A, B, PAPER_Q, np.eye(3)) == vpflip.CareStatus.NOT_STABILIZABLE
    assert not solver.has_solution


def test_unweighted_undamped_modes_raise_solver_error():
    # Undamped oscillators, controllable, Q = 0: Hamiltonian eigenvalues on the imaginary axis.
    A = np.zeros((6, 6))
    B = np.zeros((6, 3))
    for i, w in enumerate([1.0, 2.0, 5.0]):
        A[2 * i, 2 * i + 1] = 1.0
        A[2 * i + 1, 2 * i] = -(w**2)
        B[2 * i + 1, i] = 1.0
    with pytest.raises(vpflip.SolverError, match="imaginary axis"):
        vpflip.care(A, B, np.zeros((6, 6)), np.eye(3))
    solver = vpflip.CareSolver()
    status = solver.solve(A, B, np.zeros((6, 6)), np.eye(3))
    assert status == vpflip.CareStatus.IMAGINARY_AXIS_EIGENVALUES
    assert "imaginary axis" in solver.report.message


def test_shape_errors_name_the_argument():
    A, B = vpflip.attitude_sdc(PARAMS, [0.3, 0.2, 0.1], [1.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"R must be \(2, 2\) for B's 2 inputs, got shape \(3, 3\)"):
        vpflip.care(A, B[:, :2], PAPER_Q, np.eye(3))
    with pytest.raises(ValueError, match=r"B must have A's 6 rows and 1 to 6 columns, got shape \(5, 3\)"):
        vpflip.care(A, B[:5], PAPER_Q, np.eye(3))
    with pytest.raises(ValueError, match=r"A must be square with 1 to 12 states, got shape \(13, 13\)"):
        vpflip.care(np.eye(13), np.ones((13, 1)), np.eye(13), 1.0)
    with pytest.raises(ValueError, match=r"B must be a 2-D array, got shape \(6,\)"):
        vpflip.care(A, B[:, 0], PAPER_Q, 1.0)
    with pytest.raises(ValueError, match=r"B must have shape \(6, 3\)"):
        vpflip.CareSolver().solve(A, B[:, :2], PAPER_Q, np.eye(3))
    solver = vpflip.CareSolverDynamic(states=6, inputs=2)
    assert solver.solve(A, B, PAPER_Q, np.eye(3)) == vpflip.CareStatus.WRONG_SIZE
    assert solver.report.quantity == "B"


@pytest.mark.parametrize("n, m", [(1, 1), (2, 1), (4, 2), (6, 2), (6, 3), (9, 4), (12, 12)])
def test_any_size_agrees_with_scipy(n, m):
    rng = np.random.default_rng(100 * n + m)
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    C = rng.standard_normal((max(1, n // 2), n))
    Q = C.T @ C  # rank-deficient output weighting
    R = np.diag(rng.uniform(0.5, 2.0, m))
    X = vpflip.care(A, B, Q, R)
    X_ref = scipy.linalg.solve_continuous_are(A, B, Q, R)
    assert X.shape == (n, n)
    assert np.linalg.norm(X - X_ref) < 1e-8 * np.linalg.norm(X_ref)
    assert vpflip.care_relative_residual(A, B, Q, R, X) < 1e-10
    assert residual_long_double(A, B, Q, R, X) < 1e-10
    solver = vpflip.CareSolverDynamic(states=n, inputs=m)
    assert solver.solve(A, B, Q, R) == vpflip.CareStatus.OK
    assert solver.K.shape == (m, n)
    assert np.array_equal(solver.X, X) or (n, m) == (6, 3)


def test_options_are_validated():
    with pytest.raises(ValueError, match="residual_tolerance"):
        vpflip.CareOptions(residual_tolerance=-1.0)
    with pytest.raises(ValueError, match="primary"):
        vpflip.CareOptions(primary=vpflip.CareMethod.NEWTON_KLEINMAN)


@pytest.mark.parametrize("method", [vpflip.CareMethod.SIGN, vpflip.CareMethod.DOUBLING])
def test_each_cold_method_solves_the_paper_weights(method):
    A, B = vpflip.attitude_sdc(PARAMS, [1.2, 0.1, 0.3], [4.0, 0.3, -0.2])
    X = vpflip.care(A, B, PAPER_Q, np.eye(3), options=vpflip.CareOptions(method=method))
    X_scipy = scipy.linalg.solve_continuous_are(A, B, PAPER_Q, np.eye(3))
    assert np.linalg.norm(X - X_scipy) / np.linalg.norm(X_scipy) <= 1e-10
    assert vpflip.care_relative_residual(A, B, PAPER_Q, np.eye(3), X) <= 1e-12
